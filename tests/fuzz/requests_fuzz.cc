// libFuzzer: every request's conversion from bytes. The first byte picks
// an RPC, the rest are parsed as its request message (as gRPC does with a
// client's bytes) and given to the service boundary's converters
// (convert.h), which must answer with a status naming a field, never crash
// or hang: groom, environment, region, head pose, step, render and stream
// options, node-state ranges, page sizes, fingerprints.
#include <cstdint>
#include <string>

#include "convert.h"

namespace {

using namespace hairsim;

template <typename M>
bool Parse(const uint8_t* data, size_t size, M* m) {
  return m->ParseFromArray(data, static_cast<int>(size));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const uint8_t which = data[0];
  ++data, --size;
  const ServiceLimits limits;
  switch (which % 8) {
    case 0: {
      pb::CreateSessionRequest r;
      if (!Parse(data, size, &r)) return 0;
      GroomDef g;
      Environment env;
      (void)GroomFromProto(r.groom(), r.seed(), &g);
      (void)EnvironmentFromProto(r.environment(), &env);
      (void)CreateRequestFingerprint(r);
      break;
    }
    case 1: {
      pb::ApplySubstanceRequest r;
      if (!Parse(data, size, &r)) return 0;
      Region region;
      (void)RegionFromProto(r.region(), &region);
      break;
    }
    case 2: {
      pb::SetEnvironmentRequest r;
      if (!Parse(data, size, &r)) return 0;
      Environment env;
      (void)MergeEnvironment(r.environment(), &env);
      break;
    }
    case 3: {
      pb::SetHeadPoseRequest r;
      if (!Parse(data, size, &r)) return 0;
      HeadPose pose;
      (void)HeadPoseFromProto(r, &pose);
      break;
    }
    case 4: {
      pb::StepSessionRequest r;
      if (!Parse(data, size, &r)) return 0;
      StepRequest step;
      if (StepRequestFromProto(r, limits, &step).ok())
        (void)CheckStepWork(step.steps, 7744, limits);
      break;
    }
    case 5: {
      pb::RenderFrameRequest r;
      if (!Parse(data, size, &r)) return 0;
      RenderRequest rr;
      (void)RenderOptionsFromProto(r.options(), &rr);
      break;
    }
    case 6: {
      pb::StreamFramesRequest r;
      if (!Parse(data, size, &r)) return 0;
      StreamRequest s;
      (void)StreamRequestFromProto(r, limits, &s);
      break;
    }
    default: {
      pb::GetNodeStatesRequest r;
      if (!Parse(data, size, &r)) return 0;
      static const HairModel model = [] {
        HairModel m;
        GroomDef g;
        (void)GroomPreset("straight-short", 1, &g);
        g.wisp_count = 10;
        (void)BuildModel(g, MaterialDef{}, BodyDef{}, &m);
        return m;
      }();
      WispRange range;
      (void)WispRangeFromProto(r, model, limits.max_nodes_per_response, &range);
      int page = 0;
      (void)PageSizeFromProto(static_cast<int>(r.wisp_start()), &page);
    }
  }
  return 0;
}
