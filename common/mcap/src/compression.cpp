#include "tactile/mcap/compression.hpp"

#include <lz4frame.h>
#include <lz4hc.h>
#include <zstd.h>

#include <cstring>
#include <memory>

#include "tactile/core/error.hpp"

namespace tactile::mcap {

namespace {

struct ZstdCctx {
  ZSTD_CCtx* ctx = ZSTD_createCCtx();
  ~ZstdCctx() { ZSTD_freeCCtx(ctx); }
};
struct ZstdDctx {
  ZSTD_DCtx* ctx = ZSTD_createDCtx();
  ~ZstdDctx() { ZSTD_freeDCtx(ctx); }
};

}  // namespace

void compress(Compression c, int level, const uint8_t* src, size_t size, std::vector<uint8_t>& dst) {
  switch (c) {
    case Compression::None:
      dst.assign(src, src + size);
      return;
    case Compression::Zstd: {
      // One context per thread: creating it costs more than compressing a small chunk.
      thread_local ZstdCctx cctx;
      dst.resize(ZSTD_compressBound(size));
      size_t n = ZSTD_compressCCtx(cctx.ctx, dst.data(), dst.size(), src, size, level == 0 ? 1 : level);
      if (ZSTD_isError(n)) throw Error(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
      dst.resize(n);
      return;
    }
    case Compression::Lz4: {
      LZ4F_preferences_t prefs;
      std::memset(&prefs, 0, sizeof prefs);
      prefs.frameInfo.contentSize = size;
      prefs.frameInfo.blockSizeID = LZ4F_max4MB;
      prefs.compressionLevel = level > 0 ? level : 0;
      dst.resize(LZ4F_compressFrameBound(size, &prefs));
      size_t n = LZ4F_compressFrame(dst.data(), dst.size(), src, size, &prefs);
      if (LZ4F_isError(n)) throw Error(std::string("lz4 compression failed: ") + LZ4F_getErrorName(n));
      dst.resize(n);
      return;
    }
  }
}

void decompress(std::string_view compression, const uint8_t* src, size_t size, uint64_t expected_size,
                std::vector<uint8_t>& dst, const std::string& context) {
  if (compression.empty()) {
    if (size != expected_size) {
      throw InvalidInput(context + ": uncompressed chunk holds " + std::to_string(size) + " bytes but declares " +
                         std::to_string(expected_size));
    }
    dst.assign(src, src + size);
    return;
  }
  if (compression == "zstd") {
    unsigned long long declared = ZSTD_getFrameContentSize(src, size);
    if (declared == ZSTD_CONTENTSIZE_ERROR) throw InvalidInput(context + ": not a zstd frame");
    if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != expected_size) {
      throw InvalidInput(context + ": zstd frame holds " + std::to_string(declared) + " bytes but the chunk declares " +
                         std::to_string(expected_size));
    }
    dst.resize(expected_size);
    thread_local ZstdDctx dctx;
    size_t n = ZSTD_decompressDCtx(dctx.ctx, dst.data(), dst.size(), src, size);
    if (ZSTD_isError(n)) throw InvalidInput(context + ": zstd: " + ZSTD_getErrorName(n));
    if (n != expected_size) {
      throw InvalidInput(context + ": zstd gave " + std::to_string(n) + " bytes, chunk declares " +
                         std::to_string(expected_size));
    }
    return;
  }
  if (compression == "lz4") {
    LZ4F_dctx* raw = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) throw Error("lz4: cannot create context");
    std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> ctx(raw, &LZ4F_freeDecompressionContext);
    dst.resize(expected_size);
    size_t out_done = 0, in_done = 0;
    while (true) {
      size_t out_n = dst.size() - out_done;
      size_t in_n = size - in_done;
      // An empty output buffer would make LZ4F_decompress report no progress forever on bad input.
      uint8_t scratch = 0;
      uint8_t* out_p = out_n > 0 ? dst.data() + out_done : &scratch;
      if (out_n == 0) out_n = 1;
      size_t r = LZ4F_decompress(ctx.get(), out_p, &out_n, src + in_done, &in_n, nullptr);
      if (LZ4F_isError(r)) throw InvalidInput(context + ": lz4: " + LZ4F_getErrorName(r));
      if (out_p == &scratch && out_n > 0) {
        throw InvalidInput(context + ": lz4 data holds more than the declared " + std::to_string(expected_size) +
                           " bytes");
      }
      out_done += out_n;
      in_done += in_n;
      if (r == 0) break;  // frame complete
      if (in_n == 0 && out_n == 0) {
        throw InvalidInput(context + ": lz4 frame truncated after " + std::to_string(in_done) + " of " +
                           std::to_string(size) + " bytes");
      }
      if (in_done >= size) throw InvalidInput(context + ": lz4 frame truncated (no end mark)");
    }
    if (out_done != expected_size) {
      throw InvalidInput(context + ": lz4 gave " + std::to_string(out_done) + " bytes, chunk declares " +
                         std::to_string(expected_size));
    }
    return;
  }
  throw InvalidInput(context + ": unknown chunk compression '" + std::string(compression) + "'");
}

}  // namespace tactile::mcap
