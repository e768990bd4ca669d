// hairctl's --region SPEC, as a Region message:
//   all | sphere:X,Y,Z,R | box:X0,Y0,Z0,X1,Y1,Z1 | half:PX,PY,PZ,NX,NY,NZ |
//   cone:OX,OY,OZ,DX,DY,DZ,ANGLE,RANGE | section:NAME | wisps:I,J,... |
//   brush:VIEW,X,Y,R (the point X,Y in [0, 1] of a 640x480 frame of VIEW)
// (metres, radians; wisp ids whole numbers). The server checks the
// values; this checks the form.
#pragma once

#include <string>

#include "hairsim/v1/hairsim.pb.h"

namespace hairsim {

// False, with *error saying which part is wrong, when `spec` is not one.
bool ParseRegionSpec(const std::string& spec, v1::Region* out, std::string* error);

}  // namespace hairsim
