#include "tactile/inference/classify.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "tactile/core/error.hpp"
#include "tactile/core/time.hpp"

namespace tactile::inference {

WindowConfig window_for(const nn::ModelSpec& model, WindowConfig base) {
  base.stride = model.input.stride;
  base.frames = model.input.n_in;
  base.rows = model.input.rows;
  base.cols = model.input.cols;
  base.validate();
  return base;
}

Decision classify(const nn::Classifier& model, const Sampled& window) {
  const auto n = static_cast<size_t>(model.input_frames());
  if (window.frames.size() < n || window.stamps_ns.size() != window.frames.size())
    throw InvalidInput("classify: window has " + std::to_string(window.frames.size()) + " frames (" +
                       std::to_string(window.stamps_ns.size()) + " stamps), model '" + model.spec().arch +
                       "' reads " + std::to_string(n));
  const std::span<const Field> frames(window.frames.data() + (window.frames.size() - n), n);
  const int64_t t0 = monotonic_ns();
  const std::vector<float> p = model.probabilities(frames);
  Decision d;
  d.forward_ns = monotonic_ns() - t0;
  if (p.size() != d.probabilities.size())
    throw InvalidInput("classify: model '" + model.spec().arch + "' gave " + std::to_string(p.size()) +
                       " probabilities, expected " + std::to_string(d.probabilities.size()));
  size_t best = 0;
  for (size_t c = 0; c < p.size(); ++c) {
    d.probabilities[c] = p[c];
    if (p[c] > p[best]) best = c;
  }
  d.event = static_cast<EventClass>(best);
  d.window_start_ns = window.stamps_ns[window.stamps_ns.size() - n];
  d.window_end_ns = window.stamps_ns.back();
  for (size_t i = window.frames.size() - n; i < window.interpolated_at.size(); ++i) d.interpolated += window.interpolated_at[i];
  return d;
}

std::filesystem::path resolve_model_path(const std::filesystem::path& path, const std::string& what) {
  if (std::filesystem::exists(path)) return path;
  std::string tried;  // appended piecewise: GCC 12 warns falsely (-Wrestrict) on "'" + string here
  tried.append("'").append(path.string()).append("'");
  if (path.is_relative()) {
    if (const char* dir = std::getenv("TACTILE_MODELS_DIR"); dir != nullptr && *dir != '\0') {
      const std::filesystem::path alt = std::filesystem::path(dir) / path.filename();
      if (std::filesystem::exists(alt)) return alt;
      tried += " or '" + alt.string() + "' ($TACTILE_MODELS_DIR)";
    } else {
      tried += " (relative to " + std::filesystem::current_path().string() + "; $TACTILE_MODELS_DIR is not set)";
    }
  }
  throw IoError(what + " model " + tried + " does not exist (train one with `tactile train`, see docs/training.md, " +
                "or pass the path)");
}

std::string model_label(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError("cannot read model file '" + file.string() + "'");
  uint32_t h = 2166136261u;
  char buf[65536];
  while (in) {
    in.read(buf, sizeof buf);
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h ^= static_cast<uint8_t>(buf[i]);
      h *= 16777619u;
    }
  }
  char hex[16];
  std::snprintf(hex, sizeof hex, "%08x", h);
  return file.stem().string() + "@" + hex;
}

}  // namespace tactile::inference
