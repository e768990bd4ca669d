#include "flags.h"

#include <cstdlib>
#include <iomanip>

namespace hairsim {

namespace {

bool ParseInt(const std::string& s, int lo, int hi, int* out) {
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (end == s.c_str() || *end != '\0' || v < lo || v > hi) return false;
  *out = static_cast<int>(v);
  return true;
}

// A flag, given as `--name value` or `--name=value`: a string, or a whole
// number in [lo, hi].
struct Flag {
  const char* name;
  const char* value;  // what it takes, as the usage shows it
  const char* help;
  std::string Flags::*text = nullptr;
  int Flags::*number = nullptr;
  int lo = 0, hi = 0;
  const char* range = nullptr;  // [lo, hi] in words, for the error
};

const Flag kFlags[] = {
    {.name = "--listen",
     .value = "ADDR",
     .help = "address to serve on (default 127.0.0.1:50051)",
     .text = &Flags::listen},
    {.name = "--max-sessions",
     .value = "N",
     .help = "sessions held at once (default 64)",
     .number = &Flags::max_sessions,
     .lo = 1,
     .hi = 100000,
     .range = "1..100000"},
    {.name = "--max-total-nodes",
     .value = "N",
     .help = "nodes of all sessions together (default 2000000, ~1.2 KB each)",
     .number = &Flags::max_total_nodes,
     .lo = 1,
     .hi = 1 << 30,
     .range = ">= 1"},
    {.name = "--threads",
     .value = "N",
     .help = "simulation threads of each session (default 1)",
     .number = &Flags::threads,
     .lo = 1,
     .hi = 256,
     .range = "1..256"},
    {.name = "--render-contexts",
     .value = "N",
     .help = "EGL contexts rendering at once (default 2; 0: no rendering)",
     .number = &Flags::render_contexts,
     .lo = 0,
     .hi = 64,
     .range = "0..64"},
    {.name = "--idle-timeout",
     .value = "SECONDS",
     .help = "delete sessions idle this long (default 0: keep them)",
     .number = &Flags::idle_timeout,
     .lo = 0,
     .hi = 1 << 30,
     .range = "seconds >= 0"},
    {.name = "--memory-budget",
     .value = "MIB",
     .help = "memory for sessions, their scratch and frames (default 4608; docs/DEPLOY.md)",
     .number = &Flags::memory_budget,
     .lo = 64,
     .hi = 1 << 24,
     .range = "MiB >= 64"},
    {.name = "--render-platform",
     .value = "PLATFORM",
     .help = "EGL platform: auto|device|surfaceless (default auto)",
     .text = &Flags::render_platform},
    {.name = "--tls-cert",
     .value = "FILE",
     .help = "TLS certificate chain, PEM (plaintext only on loopback without it)",
     .text = &Flags::tls_cert},
    {.name = "--tls-key", .value = "FILE", .help = "its private key, PEM", .text = &Flags::tls_key},
    {.name = "--tls-client-ca",
     .value = "FILE",
     .help = "require client certificates signed by this CA, PEM (mTLS)",
     .text = &Flags::tls_client_ca},
    {.name = "--auth-tokens",
     .value = "FILE",
     .help = "tenants: SHA256-OF-TOKEN NAME QUOTA a line (SIGHUP reloads it)",
     .text = &Flags::auth_tokens},
    {.name = "--state-dir",
     .value = "DIR",
     .help = "keep every session on disk there; they come back at start",
     .text = &Flags::state_dir},
    {.name = "--jobs-dir",
     .value = "DIR",
     .help = "batch jobs' frames (default STATE_DIR/jobs, else a temporary dir)",
     .text = &Flags::jobs_dir},
    {.name = "--job-workers",
     .value = "N",
     .help = "batch jobs that run at once (default 1)",
     .number = &Flags::job_workers,
     .lo = 1,
     .hi = 64,
     .range = "1..64"},
    {.name = "--jobs-disk",
     .value = "MIB",
     .help = "frames all batch jobs may keep on disk (default 8192)",
     .number = &Flags::jobs_disk,
     .lo = 1,
     .hi = 1 << 24,
     .range = "1..16777216"},
    {.name = "--tenant-jobs-disk",
     .value = "MIB",
     .help = "frames one tenant's jobs may keep on disk (default 4096)",
     .number = &Flags::tenant_jobs_disk,
     .lo = 1,
     .hi = 1 << 24,
     .range = "1..16777216"},
    {.name = "--keep-jobs",
     .value = "SECONDS",
     .help = "how long a done job and its frames are kept (default 604800: 7 days)",
     .number = &Flags::keep_jobs,
     .lo = 1,
     .hi = 1 << 30,
     .range = "1..1073741824"},
    {.name = "--upload-idle-timeout",
     .value = "SECONDS",
     .help = "an upload whose next chunk takes longer is dropped (default 30)",
     .number = &Flags::upload_idle_timeout,
     .lo = 1,
     .hi = 3600,
     .range = "1..3600"},
    {.name = "--metrics-listen",
     .value = "ADDR",
     .help = "serve Prometheus metrics at http://ADDR/metrics (default: none)",
     .text = &Flags::metrics_listen},
    {.name = "--log-format",
     .value = "text|json",
     .help = "a line a call to stderr (default text)",
     .text = &Flags::log_format},
    {.name = "--pod",
     .value = "NAME",
     .help = "prefix of session ids (default $HAIRSIM_POD, else the host name)",
     .text = &Flags::pod},
};

}  // namespace

void PrintUsage(std::ostream& out) {
  out << "usage: hairsimd [--FLAG VALUE | --FLAG=VALUE]... | --help\n";
  for (const Flag& flag : kFlags)
    out << "  " << std::left << std::setw(28) << (std::string(flag.name) + " " + flag.value)
        << flag.help << "\n";
  out << "SIGINT/SIGTERM drain in-flight calls and exit.\n";
}

namespace {

int Usage(std::ostream& err, const std::string& why) {
  err << "hairsimd: " << why << "\n";
  PrintUsage(err);
  return 2;
}

}  // namespace

// Reads argv into *f. Returns the exit code when hairsimd should stop
// (--help, or a bad argument with the usage shown), nothing to go on.
std::optional<int> ParseFlags(int argc, const char* const* argv, Flags* f, std::ostream& out,
                              std::ostream& err) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      PrintUsage(out);
      return 0;
    }
    const size_t eq = arg.rfind("--", 0) == 0 ? arg.find('=') : std::string::npos;
    const std::string name = arg.substr(0, eq);
    const Flag* flag = nullptr;
    for (const Flag& k : kFlags)
      if (name == k.name) flag = &k;
    if (flag == nullptr) return Usage(err, "unknown argument " + arg);
    std::string value;
    if (eq != std::string::npos)
      value = arg.substr(eq + 1);
    else if (i + 1 < argc)
      value = argv[++i];
    else
      return Usage(err, name + " needs a value");
    if (flag->text != nullptr)
      f->*flag->text = value;
    else if (!ParseInt(value, flag->lo, flag->hi, &(f->*flag->number)))
      return Usage(err, name + ": " + flag->range);
  }
  return std::nullopt;
}

}  // namespace hairsim
