// Inference benchmark, run by hand (figures in docs/inference.md):
//   tests/tools/isolated bench build/bin/inference_bench [--benchmark_min_time=1] [--e2e-seconds=10]
//       [--models=DIR] [--skip-e2e]
// 1. Forward time of the service step (Google Benchmark): window sample + classifier, window sample + cascade
//    (predictor rollout of N_p fields + N_p classifications), on the models in DIR (default: the shipped
//    models/lstm.tnn and models/pixelmotionnet.tnn, else random-weight models of the paper's sizes).
// 2. End to end through DDS on loopback: this process publishes DisplacementFields at 30 Hz stamped with the
//    wall clock as they are sent; tactile-classifier / tactile-predictor run as separate processes; the
//    latency of an output is its arrival here minus the stamp of the field that completed its window
//    (ContactEvent.header.stamp = the newest field's stamp). Prints p50/p90/p99/max.
#include <benchmark/benchmark.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <thread>

#include "../../unit/classifier/test_models.hpp"
#include "tactile/core/time.hpp"
#include "tactile/dds/convert.hpp"
#include "tactile/dds/pubsub.hpp"
#include "tactile/inference/classify.hpp"
#include "tactile/inference/forecast.hpp"

extern char** environ;
namespace fs = std::filesystem;
using namespace tactile;
namespace td = tactile::dds;

namespace {

fs::path g_models;
fs::path g_classifier, g_predictor;
double g_e2e_seconds = 10.0;
bool g_skip_e2e = false;

void choose_models() {
  fs::path dir = g_models.empty() ? fs::path(TACTILE_MODELS_DIR_DEFAULT) : g_models;
  if (fs::exists(dir / "lstm.tnn") && fs::exists(dir / "pixelmotionnet.tnn")) {
    g_classifier = dir / "lstm.tnn";
    g_predictor = dir / "pixelmotionnet.tnn";
    std::printf("models: %s, %s\n", g_classifier.c_str(), g_predictor.c_str());
    return;
  }
  const fs::path tmp = fs::temp_directory_path() / ("inference-bench-" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  g_classifier = tmp / "lstm.tnn";
  g_predictor = tmp / "pixelmotionnet.tnn";
  // The paper's sizes (tools/train defaults): LSTM hidden 128, fc 64; PixelMotionNet 16 channels.
  nn::write_model_file(g_classifier, test::random_lstm(1, 12, 128, 64));
  nn::write_model_file(g_predictor, test::random_pixelmotionnet(2, 10, 16));
  std::printf("models: no shipped models in %s; random-weight models of the paper's sizes in %s\n", dir.c_str(),
              tmp.c_str());
}

std::vector<Field> stream(int n) {
  std::vector<Field> f;
  for (int i = 0; i < n; ++i) f.push_back(test::synthetic_field(i, 3));
  return f;
}

void BM_ClassifierStep(benchmark::State& st) {
  std::shared_ptr<const nn::Classifier> clf = nn::load_classifier(g_classifier);
  inference::EventWindow w(inference::window_for(clf->spec(), {}));
  const auto fields = stream(30);
  for (int i = 0; i < 30; ++i) w.push(fields[static_cast<size_t>(i)], i * 33'333'333LL);
  for (auto _ : st) {
    const auto s = w.sample();
    benchmark::DoNotOptimize(inference::classify(*clf, s));
  }
}
BENCHMARK(BM_ClassifierStep)->Unit(benchmark::kMillisecond);

void BM_ForecastStep(benchmark::State& st) {
  std::shared_ptr<const nn::Predictor> pred = nn::load_predictor(g_predictor);
  std::shared_ptr<const nn::Classifier> clf = nn::load_classifier(g_classifier);
  const inference::Forecaster f(pred, st.range(0) ? clf : nullptr, inference::trained_horizons(pred->spec()));
  inference::EventWindow w(f.window_config({}));
  const auto fields = stream(30);
  for (int i = 0; i < 30; ++i) w.push(fields[static_cast<size_t>(i)], i * 33'333'333LL);
  for (auto _ : st) {
    const auto s = w.sample();
    benchmark::DoNotOptimize(f.run(s, 66'666'666));
  }
  st.SetLabel(st.range(0) ? "rollout + classify each horizon" : "rollout only");
}
BENCHMARK(BM_ForecastStep)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

struct Child {
  pid_t pid = -1;
  ~Child() {
    if (pid > 0) {
      ::kill(pid, SIGTERM);
      int status = 0;
      ::waitpid(pid, &status, 0);
    }
  }
};

Child spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  Child c;
  if (posix_spawn(&c.pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) {
    c.pid = -1;
    throw Error("cannot start " + args[0] + ": " + std::strerror(errno));
  }
  return c;
}

template <class Out>
void end_to_end(const std::string& what, const std::vector<std::string>& service, const std::string& leaf) {
  Child child = spawn(service);
  td::ParticipantOptions po;
  po.name = "inference-bench";
  td::Participant p(po);
  using FieldMsg = tactile_msgs::msg::DisplacementField;
  td::Publisher<FieldMsg> pub(p, td::sensor_topic("left", "displacement"), td::qos(td::QosPreset::Sensor));
  std::mutex m;
  std::vector<int64_t> lat;
  td::Subscriber<Out> sub(p, td::sensor_topic("left", leaf), td::qos(td::QosPreset::Reliable),
                           [&](const Out& msg, const td::ReceiveInfo&) {
                             const int64_t d = to_nanoseconds(now_stamp()) - to_nanoseconds(td::from_msg(msg.header().stamp()));
                             std::lock_guard<std::mutex> l(m);
                             lat.push_back(d);
                           });
  uint64_t skipped = 0, windows = 0;
  td::Subscriber<tactile_msgs::msg::Diagnostics> diag(
      p, "diagnostics", td::qos(td::QosPreset::Reliable), [&](const tactile_msgs::msg::Diagnostics& d, const td::ReceiveInfo&) {
        std::lock_guard<std::mutex> l(m);
        for (const auto& c : d.counters()) {
          if (c.name() == "skipped_busy") skipped = c.value();
          if (c.name() == "windows") windows = c.value();
        }
      });
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while ((pub.matched() == 0 || sub.matched() == 0) && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (pub.matched() == 0 || sub.matched() == 0) throw Error(what + ": the service did not match within 15 s");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto fields = stream(30);
  const int n = static_cast<int>(g_e2e_seconds * 30);
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) {
    std::this_thread::sleep_until(next);
    next += std::chrono::nanoseconds(33'333'333);
    td::FieldMeta meta;
    meta.sensor = "left";
    meta.frame_index = static_cast<uint64_t>(i);
    meta.stamp = now_stamp();
    pub.publish(td::to_msg(fields[static_cast<size_t>(i) % fields.size()], meta));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // outputs in flight, one more Diagnostics
  std::lock_guard<std::mutex> l(m);
  const auto s = inference::DurationStats::summarize(lat);
  std::printf("%-30s %4zu outputs for %d fields (service: %llu windows, %llu skipped_busy): latency p50 %.3f ms  "
              "p90 %.3f ms  p99 %.3f ms  max %.3f ms\n",
              what.c_str(), lat.size(), n, static_cast<unsigned long long>(windows),
              static_cast<unsigned long long>(skipped), static_cast<double>(s.p50_ns) * 1e-6,
              static_cast<double>(s.p90_ns) * 1e-6, static_cast<double>(s.p99_ns) * 1e-6,
              static_cast<double>(s.max_ns) * 1e-6);
}

std::string bin_dir() { return fs::canonical("/proc/self/exe").parent_path().string(); }

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--models=", 0) == 0) g_models = a.substr(9);
    else if (a.rfind("--e2e-seconds=", 0) == 0) g_e2e_seconds = std::stod(a.substr(14));
    else if (a == "--skip-e2e") g_skip_e2e = true;
    else rest.push_back(argv[i]);
  }
  int n = static_cast<int>(rest.size());
  try {
    choose_models();
    benchmark::Initialize(&n, rest.data());
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    if (g_skip_e2e) return 0;
    std::printf("\nend to end through DDS (field published -> output received, %.0f s at 30 Hz, domain %d):\n",
                g_e2e_seconds, td::domain_from_environment());
    const std::string b = bin_dir();
    end_to_end<tactile_msgs::msg::ContactEvent>(
        "classifier: field -> event", {b + "/tactile-classifier", "-m", g_classifier.string(), "--log-level", "warn"},
        "events");
    end_to_end<tactile_msgs::msg::ContactForecast>(
        "predictor: field -> forecast",
        {b + "/tactile-predictor", "-m", g_predictor.string(), "-c", g_classifier.string(), "--log-level", "warn"},
        "forecast");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "inference_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
