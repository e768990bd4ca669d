#include "job_spec.h"

#include "hairsim/json_string.h"

#include <google/protobuf/util/json_util.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace hairsim {

namespace {

// A plain (unquoted) scalar as JSON: a number, true, false or null as
// such, else a string (an enum's name, a view). A quoted one is a string.
std::string Scalar(const YAML::Node& n) {
  const std::string& s = n.Scalar();
  if (n.Tag() == "!") return JsonString(s);  // quoted in the file
  if (s == "true" || s == "false" || s == "null") return s;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (!s.empty() && *end == '\0' && std::isfinite(v)) return s;
  return JsonString(s);
}

std::string ToJson(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: {
      std::string out = "{";
      for (const auto& kv : n) {
        if (out.size() > 1) out += ",";
        out += JsonString(kv.first.as<std::string>()) + ":" + ToJson(kv.second);
      }
      return out + "}";
    }
    case YAML::NodeType::Sequence: {
      std::string out = "[";
      for (const auto& item : n) {
        if (out.size() > 1) out += ",";
        out += ToJson(item);
      }
      return out + "]";
    }
    case YAML::NodeType::Scalar:
      return Scalar(n);
    default:
      return "null";
  }
}

}  // namespace

bool JobSpecFromYaml(const std::string& text, const std::string& dir, v1::JobSpec* out,
                     std::string* error) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    *error = "line " + std::to_string(e.mark.line + 1) + ": " + e.msg;
    return false;
  }
  if (!root.IsMap()) {
    *error = "the spec must be a map of JobSpec's fields";
    return false;
  }
  // session.groom.file.path: the bytes of that file. Looked up through
  // const nodes (no empty maps made on the way); the node found shares
  // root's, so remove() edits root.
  std::string file_path;
  const auto is_map = [](const YAML::Node& n) { return n.IsDefined() && n.IsMap(); };
  const YAML::Node& lookup = root;
  const YAML::Node session = lookup["session"];
  const YAML::Node groom = is_map(session) ? session["groom"] : YAML::Node();
  YAML::Node file = is_map(groom) ? groom["file"] : YAML::Node();
  if (is_map(file) && file["path"]) {
    file_path = file["path"].as<std::string>();
    file.remove("path");
    if (!file_path.empty() && file_path[0] != '/') file_path = dir + "/" + file_path;
  }
  google::protobuf::util::JsonParseOptions options;
  const auto parsed = google::protobuf::util::JsonStringToMessage(ToJson(root), out, options);
  if (!parsed.ok()) {
    *error = std::string(parsed.message());
    return false;
  }
  if (!file_path.empty()) {
    std::ifstream f(file_path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    if (!f) {
      *error = "session.groom.file.path: cannot read " + file_path;
      return false;
    }
    out->mutable_session()->mutable_groom()->mutable_file()->set_data(ss.str());
  }
  return true;
}

}  // namespace hairsim
