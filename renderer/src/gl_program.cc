#include "gl_program.h"

#include <algorithm>

namespace hairsim {

Status CompileProgram(const std::vector<std::pair<GLenum, std::string>>& stages, GLuint* out) {
  const GLuint prog = glCreateProgram();
  std::vector<GLuint> shaders;
  for (const auto& [type, src] : stages) {
    const GLuint sh = glCreateShader(type);
    const char* c = src.c_str();
    glShaderSource(sh, 1, &c, nullptr);
    glCompileShader(sh);
    GLint ok = 0;
    glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[4096];
      glGetShaderInfoLog(sh, sizeof log, nullptr, log);
      glDeleteShader(sh);
      for (GLuint s : shaders) glDeleteShader(s);
      glDeleteProgram(prog);
      return {StatusCode::kInternal, std::string("renderer: shader compile failed: ") + log};
    }
    glAttachShader(prog, sh);
    shaders.push_back(sh);
  }
  glLinkProgram(prog);
  for (GLuint s : shaders) glDeleteShader(s);
  GLint ok = 0;
  glGetProgramiv(prog, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetProgramInfoLog(prog, sizeof log, nullptr, log);
    glDeleteProgram(prog);
    return {StatusCode::kInternal, std::string("renderer: program link failed: ") + log};
  }
  *out = prog;
  return Status::Ok();
}

std::string Concat(std::initializer_list<const char*> parts) {
  std::string s;
  for (const char* p : parts) s += p;
  return s;
}

void SetInt(GLuint p, const char* n, int v) {
  glProgramUniform1i(p, glGetUniformLocation(p, n), v);
}
void SetFloat(GLuint p, const char* n, double v) {
  glProgramUniform1f(p, glGetUniformLocation(p, n), static_cast<float>(v));
}
void SetVec2(GLuint p, const char* n, double x, double y) {
  glProgramUniform2f(p, glGetUniformLocation(p, n), static_cast<float>(x), static_cast<float>(y));
}
void SetVec3(GLuint p, const char* n, const Vec3& v) {
  const Eigen::Vector3f f = v.cast<float>();
  glProgramUniform3fv(p, glGetUniformLocation(p, n), 1, f.data());
}
void SetMat(GLuint p, const char* n, const Eigen::Matrix4f& m) {
  glProgramUniformMatrix4fv(p, glGetUniformLocation(p, n), 1, GL_FALSE, m.data());
}

void Upload(GLuint buf, size_t bytes, const void* data) {
  GLint64 size = 0;
  glGetNamedBufferParameteri64v(buf, GL_BUFFER_SIZE, &size);
  bytes = std::max<size_t>(bytes, 16);
  if (static_cast<size_t>(size) < bytes) {
    glNamedBufferData(buf, static_cast<GLsizeiptr>(bytes), data, GL_DYNAMIC_DRAW);
  } else if (data != nullptr) {
    glNamedBufferSubData(buf, 0, static_cast<GLsizeiptr>(bytes), data);
  }
}

void ClearUint(GLuint buf, size_t count, uint32_t value) {
  Upload(buf, count * 4, nullptr);
  glClearNamedBufferSubData(buf, GL_R32UI, 0,
                            static_cast<GLsizeiptr>(std::max<size_t>(count * 4, 16)),
                            GL_RED_INTEGER, GL_UNSIGNED_INT, &value);
}

}  // namespace hairsim
