// What one call may ask of the server: the bounds the service checks
// requests against before it calls the core.
#pragma once

#include <cstddef>

#include "hairsim/sim/step.h"

namespace hairsim {

struct ServiceLimits {
  int max_frames_per_call = 3000;
  double max_seconds_per_call = 100.0;
  // Steps one call may take (duration / dt): 100 s at dt = 1/300 s. A
  // duration over a tiny dt would otherwise hold the session for days.
  int max_steps_per_call = 30000;
  // Work one call may ask: steps x nodes. 25M is ~3,000 figure-5 steps
  // (100 s of simulation, ~30 s on one thread): a large groom cannot hold
  // its session's lock for minutes.
  int64_t max_node_steps_per_call = 25'000'000;
  // Touching section pairs a session's step or fixative may hold (memory).
  size_t max_hair_pairs = kMaxSectionPairs;
  int max_nodes_per_response = 200000;
  // Snapshots: at most this many bytes (set from the session limits by
  // main: the largest legal snapshot), and this many imports at once (each
  // builds a model beside the sessions).
  size_t max_snapshot_bytes = 256u << 20;
  // An imported groom's strand points (SessionLimits::max_imported_points,
  // set by main), checked while the file is imported, before its wisps
  // are allocated.
  int64_t max_imported_points = 4000000;
  int max_concurrent_imports = 2;
  // Calls that hold a thread as long as the client likes (a followed
  // job's frames, a groom upload): at most this many a tenant and in all,
  // so that health and the other calls always find one of the server's
  // 256 threads.
  int long_calls_per_tenant = 8;
  int long_calls_in_all = 64;
  // An upload whose next chunk does not come within this is dropped, s.
  int upload_idle_s = 30;
  // ExportStrands: the largest file one call returns (a figure-5 groom's
  // rendered strands as .hair take 16.5 MB).
  size_t max_export_bytes = 64u << 20;
  // Batch jobs that run at once (the rest wait their turn, in order); each
  // steps with the sessions' threads and renders through the shared pool.
  int job_workers = 1;
};

}  // namespace hairsim
