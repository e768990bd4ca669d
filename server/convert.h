// Conversions between hairsim.v1 messages and the core's definitions, done
// once at the service boundary. Every check names the offending field.
#pragma once

#include <grpcpp/grpcpp.h>

#include "hairsim/renderer/scene.h"
#include "hairsim/sim/environment.h"
#include "hairsim/sim/groom.h"
#include "hairsim/sim/region.h"
#include "hairsim/v1/hairsim.pb.h"
#include "session_manager.h"

namespace hairsim {

namespace pb = ::hairsim::v1;

grpc::Status ToGrpc(const Status& s);

Status GroomFromProto(const pb::Groom& in, uint64_t seed, GroomDef* out);
void GroomToProto(const GroomDef& g, const std::string& preset, pb::Groom* out);
Status RegionFromProto(const pb::Region& in, Region* out);
// Applies the fields set in `in` to *env and validates the result.
Status MergeEnvironment(const pb::Environment& in, Environment* env);
void EnvironmentToProto(const Environment& env, pb::Environment* out);
void SessionToProto(const SessionEntry& e, const std::string& pod, pb::Session* out);

struct RenderRequest {
  RenderScene scene;  // strands and body filled in by the caller
  pb::Encoding encoding = pb::PNG;
  int quality = 1;
};
Status RenderOptionsFromProto(const pb::RenderOptions& in, RenderRequest* out);

}  // namespace hairsim
