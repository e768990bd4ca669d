// Conversions between hairsim.v1 messages and the core's definitions, done
// once at the service boundary: one function per conversion, each default
// of the API applied here. Every check names the offending field; the core's
// statuses become gRPC statuses in one place (ToGrpc).
#pragma once

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <string>

#include "hairsim/renderer/gl_renderer.h"
#include "hairsim/renderer/scene.h"
#include "hairsim/sim/body.h"
#include "hairsim/sim/brush.h"
#include "hairsim/sim/environment.h"
#include "hairsim/sim/groom.h"
#include "hairsim/sim/model.h"
#include "hairsim/sim/region.h"
#include "hairsim/sim/state.h"
#include "hairsim/sim/step.h"
#include "hairsim/sim/strand_export.h"
#include "hairsim/sim/substances.h"
#include "hairsim/v1/hairsim.pb.h"
#include "service_limits.h"
#include "session_manager.h"
#include "shot_path.h"

namespace hairsim {

namespace pb = ::hairsim::v1;

// A frame of StepSessionRequest.frames, s.
inline constexpr double kFrameSeconds = 1.0 / 30.0;
// The step of a request that leaves dt at 0, s: one step a frame.
inline constexpr double kDefaultDt = kFrameSeconds;
// Sessions a ListSessions page holds when page_size is 0, and at most.
inline constexpr int kDefaultPageSize = 50;
inline constexpr int kMaxPageSize = 1000;

grpc::Status ToGrpc(const Status& s);

// ----- Sessions -----

// The largest hair file CreateSession takes in Groom.file.data, and
// UploadGroom in its chunks (under the router's 256 MiB cap on its bodies,
// deploy/k8s/nginx.conf, with room for the stream's framing).
inline constexpr size_t kMaxGroomFileBytes = 64u << 20;
inline constexpr size_t kMaxUploadBytes = 240u << 20;

// The groom's preset name; "figure5" when unset ("file" for a groom file).
std::string PresetFromProto(const pb::Groom& in);
// A groom file's wisps hold at most `max_imported_points` strand points
// (0: no bound), refused before they are allocated.
Status GroomFromProto(const pb::Groom& in, uint64_t seed, GroomDef* out,
                      size_t max_file_bytes = kMaxGroomFileBytes, int64_t max_imported_points = 0);
void GroomToProto(const GroomDef& g, const std::string& preset, pb::Groom* out);
pb::HairInteraction HairInteractionToProto(HairInteraction interaction);
// A new session's material: the defaults, with its hair interaction
// (unspecified: volumetric, the service's default).
Status MaterialFromProto(const pb::CreateSessionRequest& in, MaterialDef* out);
// A new session's environment: the defaults with the fields set in `in`.
Status EnvironmentFromProto(const pb::Environment& in, Environment* out);
// An aimed dryer's nozzle and unit direction, m (what SetEnvironment works
// out from Dryer.aim and the session's hair).
struct DryerAim {
  Vec3 origin, direction;
};
// Applies the fields set in `in` to *env and validates the result; *env is
// unchanged on failure. A dryer.aim takes `aim` for the dryer's origin and
// direction, and is refused where there is none (a new session's).
Status MergeEnvironment(const pb::Environment& in, Environment* env, const DryerAim* aim = nullptr);
void EnvironmentToProto(const Environment& env, pb::Environment* out);
// From the session's model and published summary: needs no session lock.
void SessionToProto(const SessionEntry& e, const std::string& pod, pb::Session* out);
// 64-bit FNV-1a of the message's deterministic bytes with request_id
// cleared: what a retry with the same idempotency key must repeat.
uint64_t CreateRequestFingerprint(const pb::CreateSessionRequest& in);
// ListSessionsRequest.page_size, [0, kMaxPageSize]; 0 is kDefaultPageSize.
Status PageSizeFromProto(int page_size, int* out);

// ----- Substances and the head -----

// Every region but a brush, which needs the session (BrushFromProto).
Status RegionFromProto(const pb::Region& in, Region* out);
// A brush region's ray and radius, from its camera and point.
struct BrushRay {
  Vec3 origin, direction;  // m; unit
  double radius = 0;       // m
  double falloff = 0;      // m
};
Status BrushFromProto(const pb::Region& in, BrushRay* out);
// Dryer.aim's ray and how far short of the hair the nozzle stays.
struct AimRay {
  Vec3 origin, direction;  // m; unit
  double standoff = 0;     // m
};
Status DryerAimFromProto(const pb::Dryer::Aim& in, AimRay* out);
// The camera of a frame or a brush (`field` names it in errors).
Status CameraFromProto(const pb::Camera& in, const std::string& field, Camera* out);
// `bonds`: the session's bonds after the call.
void ApplyResultToProto(const ApplyResult& r, int bonds, pb::ApplySubstanceResponse* out);
void BrushHitToProto(const BrushHit& hit, pb::ApplySubstanceResponse* out);
// Position within 2 m of the origin; rotation_angle (rad) about a non-zero
// rotation_axis, or no rotation when the axis is zero.
Status HeadPoseFromProto(const pb::SetHeadPoseRequest& in, HeadPose* out);

// ----- Stepping -----

// `dt` (s; 0 is kDefaultDt), with the server's limit on touching pairs.
Status StepOptionsFromProto(double dt, size_t max_hair_pairs, StepOptions* out);

// A StepSession call: its step and how many steps its duration takes.
struct StepRequest {
  StepOptions options;
  int steps = 0;  // [1, limits.max_steps_per_call]
};
Status StepRequestFromProto(const pb::StepSessionRequest& in, const ServiceLimits& limits,
                            StepRequest* out);
// Whether `steps` steps of `nodes` nodes are within one call's work
// (limits.max_node_steps_per_call).
Status CheckStepWork(int64_t steps, int nodes, const ServiceLimits& limits);
// `total`: the call's steps summed; `bonds`: the session's bonds after it.
void StepProfileToProto(const StepProfile& total, int bonds, pb::StepProfile* out);
void StepResultToProto(const HairState& state, int steps_taken, const StepProfile& total,
                       pb::StepSessionResponse* out);

// ----- Node states -----

// Wisps [start, start + count) of a GetNodeStates call: within the model,
// and at most as many as fit `max_nodes` nodes (count 0: as many as fit).
struct WispRange {
  int start = 0;
  int count = 0;
};
Status WispRangeFromProto(const pb::GetNodeStatesRequest& in, const HairModel& model, int max_nodes,
                          WispRange* out);
void NodeStatesToProto(const HairModel& model, const HairState& state, WispRange range,
                       pb::GetNodeStatesResponse* out);

// ----- Rendering -----

struct RenderRequest {
  RenderScene scene;  // strands and body filled in by the caller; supersample times the size
  pb::Encoding encoding = pb::PNG;
  int quality = 1;
  int supersample = 1;  // the image is scene.width / supersample wide
};
Status RenderOptionsFromProto(const pb::RenderOptions& in, RenderRequest* out);
// Encodes `image` as `request` asks; sets the image, its encoding and size.
Status ImageToProto(const Image& image, const RenderRequest& request, pb::RenderFrameResponse* out);
// Times of a frame's stages, ms.
void RenderTimingsToProto(double geometry_ms, const RenderTimings& render, double encode_ms,
                          pb::RenderTimings* out);

// ----- Streaming -----

// A StreamFrames call. A frame catches up at most one second of simulation:
// catch_up = 1 / dt + 1 steps. A frame at least every 10 s (and the waits
// between frames end early on cancellation, deletion and shutdown).
inline constexpr double kMinStreamFps = 0.1;
struct StreamRequest {
  double fps = 10.0;   // frames per second of wall time, [kMinStreamFps, 60]
  int max_frames = 0;  // 0: until cancelled
  StepOptions step;
  int catch_up = 0;  // steps a frame may take
};
// Also checks the render options, which each frame converts again.
Status StreamRequestFromProto(const pb::StreamFramesRequest& in, const ServiceLimits& limits,
                              StreamRequest* out);
// Frame `frame` of a stream, its image already set, `steps` steps after the
// previous frame.
void StreamFrameToProto(int frame, int steps, pb::StreamFramesResponse* out);

// ----- Batch jobs -----

inline constexpr int kMaxJobFrames = 100000;
inline constexpr int kMaxStepsPerFrame = 100;
inline constexpr int kMaxJobEvents = 10000;  // and as many keys as frames
// A job's spec, converted and checked once when it is submitted (and again
// when a kept job is loaded at start-up).
struct JobPlan {
  GroomDef groom;
  std::string preset;
  MaterialDef material;
  Environment env;  // at the start
  int frames = 1;
  double fps = 30.0;
  int steps_per_frame = 1;
  StepOptions step;      // dt = 1 / (fps * steps_per_frame)
  RenderRequest render;  // every frame's; its camera from camera_path when there is one
  std::vector<CameraKeyframe> camera_path;  // increasing frames
  std::vector<HeadKeyframe> head_path;      // increasing frames
  // Indices of spec.events in the order they are done: by frame, then as given.
  std::vector<int> event_order;
};
// `to_run` false: only what a done job's frames need (their count, rate
// and encoding), not the session, events or paths.
Status JobPlanFromProto(const pb::JobSpec& in, const ServiceLimits& limits, JobPlan* out,
                        bool to_run = true);
struct JobEntry;
// The job as it stands: JobToProto takes its lock, JobToProtoLocked is
// called with it held.
void JobToProto(const JobEntry& j, pb::Job* out);
void JobToProtoLocked(const JobEntry& j, pb::Job* out);

// ----- Hair files -----

// An ExportStrands call: the file's format, what it holds, and the curve
// points per skeleton segment (RENDERED; default 4, the renderer's).
struct ExportRequest {
  HairFileFormat format = HairFileFormat::kCyHair;
  StrandSource source = StrandSource::kRendered;
  int subdivisions = 4;
};
Status ExportRequestFromProto(const pb::ExportStrandsRequest& in, ExportRequest* out);
// `field` names the format in messages ("format", "groom.file.format").
Status HairFileFormatFromProto(pb::HairFileFormat in, const std::string& field,
                               HairFileFormat* out);

}  // namespace hairsim
