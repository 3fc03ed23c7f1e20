// tactile <verb> [args...]: runs tactile-<verb> found beside this program or on PATH, like git does.
#include <dirent.h>
#include <unistd.h>

#include <climits>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace {

// One line per verb for `tactile --help`; verbs found on disk but not listed here are shown too.
const std::map<std::string, std::string> kVerbs = {
    {"topics", "list the topics on the domain with types and publisher/subscriber counts"},
    {"echo", "print the messages of a topic as text"},
    {"hz", "measure the rate and jitter of a topic"},
    {"pub", "publish a message given as YAML/JSON"},
    {"camera", "service: camera frames of one or several sensors (simulated, V4L2, video, images)"},
    {"displacement", "service: marker tracking into 30x30 displacement fields"},
    {"classifier", "service: contact events from displacement fields (LSTM)"},
    {"predictor", "service: future fields (PixelMotionNet) and forecast events"},
    {"gripper", "service: the gripper driver (simulated by default)"},
    {"orchestrator", "service: grasp orchestration on contact events"},
    {"record", "record topics into an MCAP file"},
    {"replay", "publish an MCAP recording again"},
    {"info", "summarise an MCAP recording"},
    {"mcap", "check or recover MCAP files"},
    {"sim", "simulated FingerVision: contact sheets and videos"},
    {"dataset", "generate a labelled dataset of contact events"},
    {"label", "label contact events by hand on a live sensor"},
    {"track", "track markers in a video offline into displacement fields"},
    {"calibrate", "measure a sensor's markers on its footage and write a sensor profile"},
    {"bench-mcap-record", "benchmark: tactile-record's CPU and losses at N cameras of 30 Hz"},
    {"bench-mcap-replay", "benchmark: replay timing error p50 / p99 / max"},
    {"bench-mcap-writer", "benchmark: the MCAP writer's throughput per compression"},
    {"view", "live window: camera image, markers and displacement field"},
    {"train", "train the classifiers and predictors"},
    {"eval", "evaluate models and write the paper's tables"},
    {"launch", "start the whole system (simulated or real sensors)"},
    {"grasp", "run the grasp experiments"},
};

std::string self_dir() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return {};
  buf[n] = '\0';
  std::string p(buf);
  return p.substr(0, p.rfind('/'));
}

std::set<std::string> verbs_in(const std::string& dir) {
  std::set<std::string> out;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      std::string name = e->d_name;
      if (name.rfind("tactile-", 0) == 0 && access((dir + "/" + name).c_str(), X_OK) == 0) out.insert(name.substr(8));
    }
    closedir(d);
  }
  return out;
}

void usage(FILE* f) {
  std::fprintf(f,
               "usage: tactile <command> [options]\n\n"
               "Tactile sensing stack: FingerVision -> displacement fields -> contact events -> grasping.\n\n"
               "Commands:\n");
  std::set<std::string> found = verbs_in(self_dir());
  for (const auto& [verb, text] : kVerbs) {
    std::fprintf(f, "  %-9s %s%s\n", verb.c_str(), text.c_str(), found.count(verb) ? "" : " (not built)");
  }
  for (const auto& verb : found) {
    if (!kVerbs.count(verb)) std::fprintf(f, "  %-9s\n", verb.c_str());
  }
  std::fprintf(f, "\nRun 'tactile <command> --help' for a command's options.\n"
                  "Environment: ROS_DOMAIN_ID (domain, default 0), FASTRTPS_DEFAULT_PROFILES_FILE, CYCLONEDDS_URI.\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
      std::strcmp(argv[1], "help") == 0) {
    usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string verb = argv[1];
  const std::string program = "tactile-" + verb;
  std::vector<char*> args;
  args.push_back(const_cast<char*>(program.c_str()));
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  const std::string local = self_dir() + "/" + program;
  if (access(local.c_str(), X_OK) == 0) execv(local.c_str(), args.data());
  execvp(program.c_str(), args.data());
  std::fprintf(stderr, "tactile: '%s' is not a tactile command (no %s beside %s or on PATH). See 'tactile --help'.\n",
               verb.c_str(), program.c_str(), self_dir().c_str());
  return 2;
}
