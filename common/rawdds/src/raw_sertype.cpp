#include "raw_sertype.hpp"

#include <dds/ddsi/q_radmin.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

namespace tactile::rawdds::detail {
namespace {

struct RawSerdata {
  ddsi_serdata c;
  uint32_t size;
  unsigned char* data;
};

struct RawSertype {
  ddsi_sertype c;
};

RawSerdata* new_serdata(const ddsi_sertype* type, ddsi_serdata_kind kind, size_t size) {
  auto* d = static_cast<RawSerdata*>(std::calloc(1, sizeof(RawSerdata)));
  if (d == nullptr) return nullptr;
  ddsi_serdata_init(&d->c, type, kind);
  d->size = static_cast<uint32_t>(size);
  d->data = static_cast<unsigned char*>(std::malloc(size > 0 ? size : 1));
  if (d->data == nullptr) {
    std::free(d);
    return nullptr;
  }
  // Keyless: every sample is the same instance, so the hash is the type's.
  d->c.hash = type->serdata_basehash;
  return d;
}

// --- serdata operations -------------------------------------------------------------------------------------

bool sd_eqkey(const ddsi_serdata*, const ddsi_serdata*) { return true; }

uint32_t sd_get_size(const ddsi_serdata* d) { return reinterpret_cast<const RawSerdata*>(d)->size; }

ddsi_serdata* sd_from_ser(const ddsi_sertype* type, ddsi_serdata_kind kind, const nn_rdata* fragchain, size_t size) {
  RawSerdata* d = new_serdata(type, kind, size);
  if (d == nullptr) return nullptr;
  // Fragments may overlap; copy each byte range once, in order.
  uint32_t off = 0;
  for (const nn_rdata* f = fragchain; f != nullptr; f = f->nextfrag) {
    if (f->maxp1 > off) {
      const unsigned char* payload = NN_RMSG_PAYLOADOFF(f->rmsg, NN_RDATA_PAYLOAD_OFF(f));
      const uint32_t end = f->maxp1 > size ? static_cast<uint32_t>(size) : f->maxp1;
      if (end > off) std::memcpy(d->data + off, payload + (off - f->min), end - off);
      off = end;
    }
  }
  return &d->c;
}

ddsi_serdata* sd_from_ser_iov(const ddsi_sertype* type, ddsi_serdata_kind kind, ddsrt_msg_iovlen_t niov,
                              const ddsrt_iovec_t* iov, size_t size) {
  RawSerdata* d = new_serdata(type, kind, size);
  if (d == nullptr) return nullptr;
  size_t off = 0;
  for (ddsrt_msg_iovlen_t i = 0; i < niov && off < size; ++i) {
    const size_t n = iov[i].iov_len < size - off ? iov[i].iov_len : size - off;
    std::memcpy(d->data + off, iov[i].iov_base, n);
    off += n;
  }
  return &d->c;
}

ddsi_serdata* sd_from_keyhash(const ddsi_sertype* type, const ddsi_keyhash*) {
  RawSerdata* d = new_serdata(type, SDK_KEY, 4);
  if (d == nullptr) return nullptr;
  const unsigned char header[4] = {0, 1, 0, 0};
  std::memcpy(d->data, header, 4);
  return &d->c;
}

ddsi_serdata* sd_from_sample(const ddsi_sertype* type, ddsi_serdata_kind kind, const void* sample) {
  const auto* buf = static_cast<const RawBuffer*>(sample);
  if (kind == SDK_KEY) return sd_from_keyhash(type, nullptr);
  RawSerdata* d = new_serdata(type, kind, buf->size);
  if (d == nullptr) return nullptr;
  std::memcpy(d->data, buf->data, buf->size);
  return &d->c;
}

void sd_to_ser(const ddsi_serdata* d, size_t off, size_t sz, void* out) {
  const auto* r = reinterpret_cast<const RawSerdata*>(d);
  // The protocol may ask for up to 3 bytes of padding past the end; those are undefined: give zeros.
  size_t avail = off < r->size ? r->size - off : 0;
  const size_t n = sz < avail ? sz : avail;
  if (n > 0) std::memcpy(out, r->data + off, n);
  if (sz > n) std::memset(static_cast<unsigned char*>(out) + n, 0, sz - n);
}

ddsi_serdata* sd_to_ser_ref(const ddsi_serdata* d, size_t off, size_t sz, ddsrt_iovec_t* ref) {
  const auto* r = reinterpret_cast<const RawSerdata*>(d);
  ref->iov_base = r->data + off;
  ref->iov_len = static_cast<decltype(ref->iov_len)>(sz);
  return ddsi_serdata_ref(d);
}

void sd_to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) { ddsi_serdata_unref(d); }

bool sd_to_sample(const ddsi_serdata* d, void* sample, void**, void*) {
  const auto* r = reinterpret_cast<const RawSerdata*>(d);
  auto* buf = static_cast<RawBuffer*>(sample);
  auto* copy = static_cast<uint8_t*>(std::malloc(r->size > 0 ? r->size : 1));
  if (copy == nullptr) return false;
  std::memcpy(copy, r->data, r->size);
  std::free(const_cast<uint8_t*>(buf->data));
  buf->data = copy;
  buf->size = r->size;
  return true;
}

ddsi_serdata* sd_to_untyped(const ddsi_serdata* d) {
  RawSerdata* k = new_serdata(d->type, SDK_KEY, 4);
  if (k == nullptr) return nullptr;
  const unsigned char header[4] = {0, 1, 0, 0};
  std::memcpy(k->data, header, 4);
  k->c.type = nullptr;  // untyped by definition
  return &k->c;
}

bool sd_untyped_to_sample(const ddsi_sertype*, const ddsi_serdata*, void* sample, void**, void*) {
  auto* buf = static_cast<RawBuffer*>(sample);
  std::free(const_cast<uint8_t*>(buf->data));
  buf->data = nullptr;
  buf->size = 0;
  return true;
}

void sd_free(ddsi_serdata* d) {
  auto* r = reinterpret_cast<RawSerdata*>(d);
  std::free(r->data);
  std::free(r);
}

size_t sd_print(const ddsi_sertype*, const ddsi_serdata* d, char* buf, size_t size) {
  return static_cast<size_t>(std::snprintf(buf, size, "(raw sample, %u bytes)", reinterpret_cast<const RawSerdata*>(d)->size));
}

void sd_get_keyhash(const ddsi_serdata*, ddsi_keyhash* buf, bool) { std::memset(buf, 0, sizeof(*buf)); }

const ddsi_serdata_ops kSerdataOps = {
    sd_eqkey,   sd_get_size,   sd_from_ser,        sd_from_ser_iov,      sd_from_keyhash,
    sd_from_sample, sd_to_ser, sd_to_ser_ref,      sd_to_ser_unref,      sd_to_sample,
    sd_to_untyped,  sd_untyped_to_sample, sd_free, sd_print,             sd_get_keyhash,
#ifdef DDS_HAS_SHM
    nullptr,    nullptr,
#endif
};

// --- sertype operations -------------------------------------------------------------------------------------

void st_free(ddsi_sertype* tp) {
  ddsi_sertype_fini(tp);
  delete reinterpret_cast<RawSertype*>(tp);
}

void st_zero_samples(const ddsi_sertype*, void* samples, size_t count) {
  std::memset(samples, 0, count * sizeof(RawBuffer));
}

void st_realloc_samples(void** ptrs, const ddsi_sertype*, void* old, size_t oldcount, size_t count) {
  auto* n = static_cast<RawBuffer*>(std::realloc(old, count * sizeof(RawBuffer)));
  if (n != nullptr && count > oldcount) std::memset(n + oldcount, 0, (count - oldcount) * sizeof(RawBuffer));
  for (size_t i = 0; i < count; ++i) ptrs[i] = n + i;
}

void st_free_samples(const ddsi_sertype*, void** ptrs, size_t count, dds_free_op_t op) {
  if (count == 0) return;
  auto* first = static_cast<RawBuffer*>(ptrs[0]);
  if (op & DDS_FREE_CONTENTS_BIT) {
    for (size_t i = 0; i < count; ++i) std::free(const_cast<uint8_t*>(static_cast<RawBuffer*>(ptrs[i])->data));
  }
  if (op & DDS_FREE_ALL_BIT) std::free(first);
}

bool st_equal(const ddsi_sertype*, const ddsi_sertype*) { return true; }
uint32_t st_hash(const ddsi_sertype*) { return 0x7ac711e5u; }

size_t st_serialized_size(const ddsi_sertype*, const void* sample) { return static_cast<const RawBuffer*>(sample)->size; }

bool st_serialize_into(const ddsi_sertype*, const void* sample, void* dst, size_t dst_size) {
  const auto* buf = static_cast<const RawBuffer*>(sample);
  if (dst_size < buf->size) return false;
  std::memcpy(dst, buf->data, buf->size);
  return true;
}

const ddsi_sertype_ops kSertypeOps = {
    ddsi_sertype_v0, nullptr, st_free, st_zero_samples, st_realloc_samples, st_free_samples, st_equal, st_hash,
    nullptr /* type_id: no type discovery for raw topics */, nullptr /* type_map */, nullptr /* type_info */,
    nullptr /* derive_sertype */, st_serialized_size, st_serialize_into,
};

}  // namespace

ddsi_sertype* make_raw_sertype(const std::string& type_name) {
  auto* st = new RawSertype{};
  ddsi_sertype_init(&st->c, type_name.c_str(), &kSertypeOps, &kSerdataOps, true);
  return &st->c;
}

}  // namespace tactile::rawdds::detail
