// How the points of a file (hair strands, a head mesh) map into the head
// frame (+Y up, facing +Z, metres, the default head's centre at the
// origin): scaled, turned so that the file's up is +Y, turned about +Y,
// then moved. Files come in millimetres, centimetres or metres, with +Y,
// +Z or +X up; what a caller leaves unset is guessed from the data
// (GuessHairFrame, PlaceHeadMesh in head_mesh.h).
#pragma once

#include <cstdint>
#include <string>

#include "hairsim/sim/hair_file.h"
#include "hairsim/sim/math.h"

namespace hairsim {

enum class UpAxis : uint8_t { kAuto, kX, kY, kZ, kNegX, kNegY, kNegZ };
const char* UpAxisName(UpAxis up);  // "auto", "+x", "+y", "+z", "-x", "-y", "-z"
// False for a name that is none of UpAxisName's.
bool ParseUpAxis(const std::string& name, UpAxis* out);

struct FileFrame {
  double scale = 1.0;          // metres per file unit, > 0
  UpAxis up = UpAxis::kY;      // the file's up; never kAuto once resolved
  int turns = 0;               // quarter turns about +Y after the up turn, [0, 3]
  Vec3 offset = Vec3::Zero();  // m, added last
  // A file point in the head frame: offset + Ry(turns) U(up) scale p,
  // U the right-handed turn that takes the file's up to +Y.
  Vec3 Apply(const Vec3& p) const;
  // The direction (unit) of a file direction in the head frame.
  Vec3 Turn(const Vec3& d) const;
};

// Metres per unit from the longest side of a file's box alone: over 500
// units millimetres, over 5 centimetres, else metres (a head mesh read on
// its own; hair has more to go on).
double GuessMetresPerUnit(double extent);

// Hair's scale and up axis, each as given (scale > 0, up not kAuto) or
// guessed, turns 0 and no offset. Guesses (docs/MODEL.md, "Imported hair"):
//  - up: the axis nearest to where the hair grows from: the direction
//    from the centre of a sphere fitted to the roots to their centroid,
//    where the roots lie on such a cap, plus half the strands' mean
//    root-to-tip direction reversed (all of it where there is no cap);
//  - scale: of millimetres, centimetres and metres, the one under which
//    the hair's extent, median strand length, median segment length,
//    roots' spacing and the radius of the roots' sphere lie nearest (in
//    log) to a human head's, each cue weighted by how much it says.
// `strands` must hold at least one strand (ReadHairFile's invariants).
FileFrame GuessHairFrame(const StrandSet& strands, double scale, UpAxis up);

}  // namespace hairsim
