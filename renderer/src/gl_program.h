// Small OpenGL helpers of the GL backend: shader programs from sources,
// uniforms by name, and buffers that grow to fit. Need a current context.
#pragma once

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <Eigen/Core>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "hairsim/sim/math.h"
#include "hairsim/sim/status.h"

namespace hairsim {

// Compiles and links the stages (type, source) into *out; the message
// carries the driver's log on failure.
Status CompileProgram(const std::vector<std::pair<GLenum, std::string>>& stages, GLuint* out);
// The sources one after another (a program's version line, its shared
// parts, then its own).
std::string Concat(std::initializer_list<const char*> parts);

void SetInt(GLuint program, const char* name, int v);
void SetFloat(GLuint program, const char* name, double v);
void SetVec2(GLuint program, const char* name, double x, double y);
void SetVec3(GLuint program, const char* name, const Vec3& v);
void SetMat(GLuint program, const char* name, const Eigen::Matrix4f& m);

// Uploads `bytes` of data into buf (zeros when data is null), growing it
// when it is smaller; never shrinks it (at least 16 bytes).
void Upload(GLuint buf, size_t bytes, const void* data);
// Sets `count` words of buf to value, growing it to fit.
void ClearUint(GLuint buf, size_t count, uint32_t value);

}  // namespace hairsim
