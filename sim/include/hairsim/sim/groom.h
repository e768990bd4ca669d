// Groom definitions: the seeded description from which a hairstyle's rest
// shape is generated.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "hairsim/sim/math.h"
#include "hairsim/sim/status.h"

namespace hairsim {

struct ImportedGroom;  // groom_import.h
struct HeadMesh;       // head_mesh.h

enum class HairStyle { kStraight, kWavy, kCurly };
enum class HairLength { kShort, kMedium, kLong };

struct GroomDef {
  HairStyle style = HairStyle::kStraight;
  double length = 0.35;  // global skeleton length (hanging length), m
  int wisp_count = 121;
  int strands_per_wisp = 20;    // rendered strands per wisp
  int nodes_per_skeleton = 16;  // nodes of each skeleton, root included
  // Interpolated children per wisp (model.h's ChildStrand): strands drawn
  // between neighbouring wisps, not simulated; the renderer's level of
  // detail draws them only where strands are drawn one by one.
  int children_per_wisp = 20;
  double curl_radius = 0.010;           // radius of curls / amplitude of waves, m
  double curl_period = 0.10;            // length along the global skeleton of one curl / wave, m
  double wisp_radius = 0.006;           // dry cross-section radius DR, m
  double length_jitter = 0.08;          // relative random variation of wisp length
  Vec3 color = Vec3(0.30, 0.20, 0.12);  // linear RGB albedo of the hair
  double color_jitter = 0.06;           // relative per-strand albedo variation
  uint64_t seed = 1;
  // Hair from a file (groom_import.h) instead of the generated style: its
  // skeletons, strands and colours; wisp_count, strands_per_wisp and
  // nodes_per_skeleton must be its counts, and the style fields are unused.
  std::shared_ptr<const ImportedGroom> imported;
  // The head the hair is made for, when it is a mesh (head_mesh.h): a
  // session of this groom grows and collides on it (BodyForHeadMesh).
  // Not kept by snapshots as such: the model's body holds it.
  std::shared_ptr<const HeadMesh> head_mesh;
};

inline GroomDef DefaultGroomDef() {
  return GroomDef{};
}

// Hanging length of the named length classes, m.
double LengthOf(HairLength length);

// Builds a groom of a style and length class with default wisp counts.
GroomDef MakeGroomDef(HairStyle style, HairLength length, uint64_t seed);

// Named presets; "figure5" is the paper's section-7 figure: long red curly
// hair, 9,680 strands in 484 wisps of 20, 16 nodes per skeleton.
// Others: "straight-short", "straight-medium", "straight-long", "wavy-...",
// "curly-...". Returns NOT_FOUND for an unknown name.
Status GroomPreset(const std::string& name, uint64_t seed, GroomDef* out);

// Checks every field of a groom definition; the message names the field.
Status ValidateGroomDef(const GroomDef& def);

// The same hair cut into wisps of `strands` strands each: the wisp's
// cross-section follows its strands (radius x sqrt(strands / before)), so
// the hair's volume stays the groom's; children_per_wisp becomes
// `strands` too.
void SetStrandsPerWisp(int strands, GroomDef* groom);

}  // namespace hairsim
