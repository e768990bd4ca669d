// hairsimd's flags: the table of every flag (name, value, help, bounds)
// and the parser of a command line, `--name value` or `--name=value`.
#pragma once

#include <optional>
#include <ostream>
#include <string>

namespace hairsim {

struct Flags {
  std::string listen = "127.0.0.1:50051";
  int max_sessions = 64;
  int max_total_nodes = 2000000;  // of all sessions together (memory)
  int threads = 1;                // simulation threads of each session
  int render_contexts = 2;        // EGL contexts rendering at once
  int idle_timeout = 0;           // s; 0 keeps idle sessions forever
  int memory_budget = 4608;       // MiB the sessions, their scratch and frames may hold
  std::string render_platform = "auto";
  std::string pod;                               // default: $HAIRSIM_POD, else the host name
  std::string tls_cert, tls_key, tls_client_ca;  // PEM files (hairsim::TlsFiles)
  std::string auth_tokens;                       // tenants' file; empty: no tenants
  std::string state_dir;                         // sessions kept on disk; empty: memory only
  // Batch jobs and their frames; empty: STATE_DIR/jobs, or without a state
  // dir a temporary directory removed at exit.
  std::string jobs_dir;
  int job_workers = 1;  // jobs that run at once
  // MiB of frames all jobs, and one tenant's jobs, may keep on disk (the
  // state volume is 10 GiB: room is left for the sessions).
  int jobs_disk = 8192;
  int tenant_jobs_disk = 4096;
  int keep_jobs = 7 * 24 * 3600;    // s a done job and its frames are kept
  int upload_idle_timeout = 30;     // s an upload may wait between chunks
  std::string metrics_listen;       // Prometheus /metrics; empty: none
  std::string log_format = "text";  // text|json, one line a call to stderr
};

// Reads argv into *f. Returns the exit code when hairsimd should stop
// (--help: the usage to `out`, 0; a bad argument: why and the usage to
// `err`, 2), nothing to go on.
std::optional<int> ParseFlags(int argc, const char* const* argv, Flags* f, std::ostream& out,
                              std::ostream& err);
// The usage, every flag with its help.
void PrintUsage(std::ostream& out);

}  // namespace hairsim
