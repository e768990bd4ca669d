// hairctl: the debugging client of hairsimd.
//   hairctl [--server ADDR] [--json] COMMAND ...
// Every command prints a one-line error and exits non-zero on failure;
// --json prints the response message as JSON. Flags take `--flag value` or
// `--flag=value`; the commands are the table kCommands.
#include <google/protobuf/util/json_util.h>
#include <grpcpp/grpcpp.h>

#include <spawn.h>
#include <sys/wait.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <vector>

#include "grpc/health/v1/health.grpc.pb.h"
#include "hairsim/renderer/encode.h"
#include "hairsim/sim/cpu_check.h"
#include "hairsim/sim/scenes.h"
#include "hairsim/status_name.h"
#include "hairsim/v1/hairsim.grpc.pb.h"
#include "job_spec.h"
#include "region_spec.h"

namespace pb = hairsim::v1;
using Clock = std::chrono::steady_clock;

namespace {

struct Args {
  std::vector<std::string> positional;         // the command and its arguments
  std::map<std::string, std::string> options;  // --name value (or "" for switches)
  bool Has(const std::string& k) const { return options.count(k) > 0; }
  std::string Get(const std::string& k, const std::string& d = "") const {
    auto it = options.find(k);
    return it == options.end() ? d : it->second;
  }
};

// Options that take no value.
bool IsSwitch(const std::string& name) {
  return name == "--json" || name == "--no-shadows" || name == "--transparent" || name == "--mp4" ||
         name == "--follow" || name == "--no-wait";
}

[[noreturn]] void Die(const std::string& msg) {
  std::cerr << "hairctl: " << msg << "\n";
  std::exit(1);
}

double Num(const std::string& s, const std::string& what) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0') Die(what + ": not a number: '" + s + "'");
  return v;
}

// An int flag: a whole number that fits (static_cast of 1e99 or 2.5 would
// send garbage or a silently different value).
int Int(const std::string& s, const std::string& what) {
  const double v = Num(s, what);
  if (!(v == std::floor(v)) || v < INT32_MIN || v > INT32_MAX)
    Die(what + ": not a whole number in int range: '" + s + "'");
  return static_cast<int>(v);
}

uint64_t Seed(const std::string& s, const std::string& what) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
  if (s.empty() || s[0] == '-' || *end != '\0' || errno == ERANGE)
    Die(what + ": not a whole number in [0, 2^64): '" + s + "'");
  return v;
}

std::vector<double> Nums(const std::string& s, size_t n, const std::string& what) {
  std::vector<double> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(Num(item, what));
  if (n != 0 && out.size() != n)
    Die(what + ": expected " + std::to_string(n) + " comma-separated numbers");
  return out;
}

void SetVec(const std::vector<double>& v, pb::Vec3* out) {
  out->set_x(v[0]);
  out->set_y(v[1]);
  out->set_z(v[2]);
}

std::string JobName(const std::string& s) {
  return s.rfind("jobs/", 0) == 0 ? s : "jobs/" + s;
}

std::string SessionName(const std::string& s) {
  return s.rfind("sessions/", 0) == 0 ? s : "sessions/" + s;
}

void ParseRegion(const std::string& spec, pb::Region* r) {
  std::string error;
  if (!hairsim::ParseRegionSpec(spec, r, &error)) Die(error);
}

std::string ReadFile(const std::string& path);

// How to reach the server: its address, TLS (a CA to trust; a certificate
// and key of our own where it asks for one) and the tenant's token.
struct Connection {
  std::string addr = "127.0.0.1:50051";
  std::string tls_ca, tls_cert, tls_key;  // PEM files; none: plaintext
  std::string tls_server_name;            // the name to check the certificate for, if not addr's
  std::string token;                      // sent as authorization: Bearer
  bool json = false;
};

Connection ConnectionFromArgs(const Args& a) {
  Connection c;
  c.addr = a.Get("--server", c.addr);
  c.tls_ca = a.Get("--tls-ca");
  c.tls_cert = a.Get("--tls-cert");
  c.tls_key = a.Get("--tls-key");
  c.tls_server_name = a.Get("--tls-server-name");
  if (c.tls_cert.empty() != c.tls_key.empty()) Die("--tls-cert and --tls-key go together");
  if (!c.tls_cert.empty() && c.tls_ca.empty()) Die("--tls-cert needs --tls-ca");
  const char* env = std::getenv("HAIRSIM_TOKEN");
  c.token = a.Get("--token", env != nullptr ? env : "");
  c.json = a.Has("--json");
  return c;
}

std::shared_ptr<grpc::ChannelCredentials> Credentials(const Connection& c) {
  if (c.tls_ca.empty()) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions o;
  o.pem_root_certs = ReadFile(c.tls_ca);
  if (!c.tls_cert.empty()) {
    o.pem_cert_chain = ReadFile(c.tls_cert);
    o.pem_private_key = ReadFile(c.tls_key);
  }
  return grpc::SslCredentials(o);
}

class Client {
 public:
  explicit Client(const Connection& c)
      : channel_(grpc::CreateCustomChannel(c.addr, Credentials(c), Args(c))),
        stub_(pb::HairSimulation::NewStub(channel_)),
        json_(c.json),
        addr_(c.addr),
        token_(c.token) {}

  // Large frames and snapshots: the server allows 256 MiB messages.
  static grpc::ChannelArguments Args(const Connection& c) {
    grpc::ChannelArguments a;
    if (!c.tls_server_name.empty()) a.SetSslTargetNameOverride(c.tls_server_name);
    a.SetMaxReceiveMessageSize(256 << 20);
    a.SetMaxSendMessageSize(256 << 20);
    return a;
  }

  // A context carrying the session's or job's id ("POD.ID", after the
  // collection) for pod-affine routing (x-session-id).
  std::unique_ptr<grpc::ClientContext> Ctx(const std::string& name = "", int seconds = 600) {
    auto c = std::make_unique<grpc::ClientContext>();
    c->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(seconds));
    if (!name.empty()) c->AddMetadata("x-session-id", name.substr(name.find('/') + 1));
    if (!token_.empty()) c->AddMetadata("authorization", "Bearer " + token_);
    return c;
  }
  void Check(const grpc::Status& s, const std::string& what) {
    if (!s.ok())
      Die(what + " failed: " + std::string(hairsim::StatusCodeName(s.error_code())) + ": " +
          s.error_message() +
          (s.error_code() == grpc::StatusCode::UNAVAILABLE
               ? " (is hairsimd running on " + addr_ + "?)"
               : ""));
  }
  void Print(const google::protobuf::Message& m, const std::string& text) {
    if (json_) {
      std::string out;
      google::protobuf::util::JsonPrintOptions o;
      o.always_print_primitive_fields = true;
      (void)google::protobuf::util::MessageToJsonString(m, &out, o);
      std::cout << out << "\n";
    } else {
      std::cout << text << "\n";
    }
  }
  pb::HairSimulation::Stub* stub() { return stub_.get(); }
  std::shared_ptr<grpc::Channel> channel() { return channel_; }
  bool json() const { return json_; }

 private:
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<pb::HairSimulation::Stub> stub_;
  bool json_;
  std::string addr_;
  std::string token_;
};

// A progress bar on stderr, shown once an operation has taken over a second.
class Progress {
 public:
  explicit Progress(std::string label) : label_(std::move(label)), start_(Clock::now()) {}
  void Update(double fraction) {
    if (Clock::now() - start_ < std::chrono::seconds(1) || !isatty(2)) return;
    const int width = 30, full = static_cast<int>(fraction * width);
    std::fprintf(stderr, "\r%s [%s%s] %3d%%", label_.c_str(), std::string(full, '#').c_str(),
                 std::string(width - full, '.').c_str(), static_cast<int>(fraction * 100));
    shown_ = true;
  }
  ~Progress() {
    if (shown_) std::fprintf(stderr, "\n");
  }

 private:
  std::string label_;
  Clock::time_point start_;
  bool shown_ = false;
};

// The hair interaction by the proto enum's own names, in lower case
// ("pairwise", "volumetric").
std::string InteractionName(pb::HairInteraction i) {
  std::string name = pb::HairInteraction_Name(i);
  for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return name;
}

pb::HairInteraction ParseInteraction(const std::string& text) {
  for (pb::HairInteraction i : {pb::PAIRWISE, pb::VOLUMETRIC})
    if (text == InteractionName(i)) return i;
  Die("--interaction: '" + text + "' is not pairwise or volumetric");
}

std::string Describe(const pb::Session& s) {
  std::ostringstream o;
  o << s.name() << "  " << s.groom().preset() << "  " << s.wisps() << " wisps, " << s.strands()
    << " strands, t=" << s.simulated_time() << " s, wetness " << s.mean_wetness() << ", fixative "
    << s.mean_fixative() << ", bonds " << s.bonds() << ", pod " << s.pod() << ", "
    << InteractionName(s.hair_interaction());
  return o.str();
}

// The format a file names: `name` if given, else the file's extension.
std::string FormatName(const std::string& name, const std::string& file) {
  if (!name.empty()) return name;
  const size_t dot = file.rfind('.');
  return dot == std::string::npos ? "" : file.substr(dot + 1);
}

// A hair file's format: `name` if given, else the file's extension.
pb::HairFileFormat HairFormat(const std::string& given, const std::string& file,
                              const std::string& flag) {
  const std::string name = FormatName(given, file);
  if (name == "hair") return pb::HAIR_FILE_FORMAT_HAIR;
  if (name == "data") return pb::HAIR_FILE_FORMAT_DATA;
  if (name == "ply") return pb::HAIR_FILE_FORMAT_PLY;
  Die(flag + " hair, data or ply (or a file ending in one), not '" + name + "'");
}

// The up axes by the names hairctl gives them (--up, the import's line).
constexpr std::pair<const char*, pb::UpAxis> kUpAxes[] = {{"auto", pb::UP_AXIS_UNSPECIFIED},
                                                          {"x", pb::UP_AXIS_X},
                                                          {"y", pb::UP_AXIS_Y},
                                                          {"z", pb::UP_AXIS_Z},
                                                          {"-x", pb::UP_AXIS_NEG_X},
                                                          {"-y", pb::UP_AXIS_NEG_Y},
                                                          {"-z", pb::UP_AXIS_NEG_Z}};

// --up auto|x|y|z|-x|-y|-z (or +x, +y, +z): the up axis of create's hair
// file (and its head mesh); auto (the default) leaves it to the server.
pb::UpAxis UpAxisFlag(const Args& a) {
  std::string up = a.Get("--up", "auto");
  const std::string given = up;
  if (up.size() == 2 && up[0] == '+') up.erase(0, 1);
  for (const auto& [name, axis] : kUpAxes)
    if (up == name) return axis;
  Die("create: --up auto, x, y, z, -x, -y or -z, not '" + given + "'");
}

// What the server made of a hair file, one line for a person.
std::string DescribeImport(const pb::ImportReport& r) {
  const char* up = "?";
  for (const auto& [name, axis] : kUpAxes)
    if (axis == r.up() && axis != pb::UP_AXIS_UNSPECIFIED) up = name;
  char line[512];
  std::snprintf(line, sizeof line,
                "imported %d of %d strands as %d wisps: %g m per unit%s, up %s%s, %d quarter "
                "turns, offset (%.3f, %.3f, %.3f) m; left out %d (reader) %d (zero length) %d "
                "(outliers); fibre radius: %s; head %s",
                r.strands_kept(), r.strands_in_file(), r.wisps(), r.scale(),
                r.scale_guessed() ? " (guessed)" : "", up, r.up_guessed() ? " (guessed)" : "",
                r.quarter_turns(), r.offset().x(), r.offset().y(), r.offset().z(),
                r.dropped_by_reader(), r.dropped_zero_length(), r.dropped_outliers(),
                r.fibre_radius_from().c_str(),
                r.head_fitted() ? "fitted to the roots" : "as given or placed under the roots");
  return line;
}

pb::Session Create(Client& c, const Args& a) {
  pb::CreateSessionRequest req;
  if (a.Has("--groom-file")) {
    const std::string file = a.Get("--groom-file");
    pb::GroomFile* f = req.mutable_groom()->mutable_file();
    f->set_format(HairFormat(a.Get("--file-format"), file, "create: --file-format"));
    f->set_data(ReadFile(file));
    if (a.Has("--scale")) f->set_scale(Num(a.Get("--scale"), "--scale"));
    f->set_up(UpAxisFlag(a));
  } else {
    req.mutable_groom()->set_preset(a.Get("--preset", "figure5"));
  }
  if (a.Has("--head-mesh")) {  // in the hair file's units and up axis
    const std::string file = a.Get("--head-mesh");
    pb::HeadMesh* m = req.mutable_groom()->mutable_head_mesh();
    const std::string format = FormatName(a.Get("--mesh-format"), file);
    if (format == "obj")
      m->set_format(pb::MESH_FORMAT_OBJ);
    else if (format == "ply")
      m->set_format(pb::MESH_FORMAT_PLY);
    else
      Die("create: --mesh-format obj or ply (or a --head-mesh file ending in one), not '" + format +
          "'");
    m->set_data(ReadFile(file));
    // With a hair file the mesh shares its scale and up axis.
    if (!a.Has("--groom-file")) {
      if (a.Has("--scale")) m->set_scale(Num(a.Get("--scale"), "--scale"));
      m->set_up(UpAxisFlag(a) == pb::UP_AXIS_UNSPECIFIED ? pb::UP_AXIS_Y : UpAxisFlag(a));
    }
  }
  if (a.Has("--wisps")) req.mutable_groom()->set_wisp_count(Int(a.Get("--wisps"), "--wisps"));
  if (a.Has("--strands"))
    req.mutable_groom()->set_strands_per_wisp(Int(a.Get("--strands"), "--strands"));
  if (a.Has("--nodes"))
    req.mutable_groom()->set_nodes_per_skeleton(Int(a.Get("--nodes"), "--nodes"));
  if (a.Has("--children"))
    req.mutable_groom()->set_children_per_wisp(Int(a.Get("--children"), "--children"));
  req.set_seed(Seed(a.Get("--seed", "1"), "--seed"));
  req.set_session_id(a.Get("--id"));
  req.set_request_id(a.Get("--request-id"));
  // Unset: the server's default.
  if (a.Has("--interaction")) req.set_hair_interaction(ParseInteraction(a.Get("--interaction")));
  pb::CreateSessionResponse resp;
  if (!req.groom().has_file()) {
    c.Check(c.stub()->CreateSession(c.Ctx().get(), req, &resp), "create");
    return resp.session();
  }
  // A groom file goes up in chunks (UploadGroom), whatever its size.
  std::string data = std::move(*req.mutable_groom()->mutable_file()->mutable_data());
  req.mutable_groom()->mutable_file()->clear_data();
  auto ctx = c.Ctx();
  auto writer = c.stub()->UploadGroom(ctx.get(), &resp);
  pb::UploadGroomRequest msg;
  *msg.mutable_session() = req;
  constexpr size_t kChunk = 1u << 20;
  for (size_t at = 0; at == 0 || at < data.size(); at += kChunk) {
    msg.set_chunk(data.substr(at, kChunk));
    if (!writer->Write(msg)) break;  // the server refused: Finish says why
    msg.clear_session();
  }
  writer->WritesDone();
  c.Check(writer->Finish(), "create");
  return resp.session();
}

void Step(Client& c, const std::string& name, int frames, double dt,
          pb::StepSessionResponse* last) {
  Progress bar("step " + name);
  const int chunk = 15;
  for (int done = 0; done < frames; done += chunk) {
    pb::StepSessionRequest req;
    req.set_name(name);
    req.set_frames(std::min(chunk, frames - done));
    req.set_dt(dt);
    c.Check(c.stub()->StepSession(c.Ctx(name).get(), req, last), "step");
    bar.Update(static_cast<double>(done + req.frames()) / frames);
  }
}

void ReadRenderOptions(const Args& a, pb::RenderOptions* o) {
  o->mutable_camera()->set_view(a.Get("--view", "three-quarter"));
  if (a.Has("--distance"))
    o->mutable_camera()->set_distance(Num(a.Get("--distance"), "--distance"));
  o->set_width(Int(a.Get("--width", "640"), "--width"));
  o->set_height(Int(a.Get("--height", "480"), "--height"));
  const std::string enc = a.Get("--encoding", "png");
  if (enc == "png")
    o->set_encoding(pb::PNG);
  else if (enc == "jpeg" || enc == "jpg")
    o->set_encoding(pb::JPEG);
  else if (enc == "raw")
    o->set_encoding(pb::RAW_RGBA);
  else
    Die("--encoding: png, jpeg or raw");
  if (a.Has("--quality")) o->set_quality(Int(a.Get("--quality"), "--quality"));
  if (a.Has("--no-shadows")) o->set_shadows(false);
  if (a.Has("--max-strand-stride"))
    o->set_max_strand_stride(Int(a.Get("--max-strand-stride"), "--max-strand-stride"));
  if (a.Has("--supersample")) o->set_supersample(Int(a.Get("--supersample"), "--supersample"));
  if (a.Has("--transparent")) o->set_transparent(true);
}

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f << bytes;
  if (!f) Die("cannot write " + path);
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) Die("cannot read " + path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Positional argument i of the command (0 is the command's name).
std::string Arg(const Args& a, size_t i, const char* what) {
  if (a.positional.size() <= i) Die(a.positional[0] + ": missing " + what);
  return a.positional[i];
}

// ----- Commands: each returns the exit code -----

int CreateCommand(Client& c, const Args& a) {
  const pb::Session s = Create(c, a);
  if (s.has_imported() && !c.json())
    std::fprintf(stderr, "%s\n", DescribeImport(s.imported()).c_str());
  c.Print(s, s.name());
  return 0;
}

int ListCommand(Client& c, const Args& a) {
  pb::ListSessionsRequest req;
  req.set_page_size(Int(a.Get("--page-size", "0"), "--page-size"));
  pb::ListSessionsResponse all;
  do {
    pb::ListSessionsResponse resp;
    c.Check(c.stub()->ListSessions(c.Ctx().get(), req, &resp), "list");
    for (const auto& s : resp.sessions()) *all.add_sessions() = s;
    req.set_page_token(resp.next_page_token());
  } while (!req.page_token().empty());
  std::string text;
  for (const auto& s : all.sessions()) text += Describe(s) + "\n";
  c.Print(all, text.empty() ? "(no sessions)" : text.substr(0, text.size() - 1));
  return 0;
}

int GetCommand(Client& c, const Args& a) {
  pb::GetSessionRequest req;
  req.set_name(SessionName(Arg(a, 1, "NAME")));
  pb::GetSessionResponse resp;
  c.Check(c.stub()->GetSession(c.Ctx(req.name()).get(), req, &resp), "get");
  c.Print(resp, Describe(resp.session()));
  return 0;
}

int DeleteCommand(Client& c, const Args& a) {
  pb::DeleteSessionRequest req;
  req.set_name(SessionName(Arg(a, 1, "NAME")));
  pb::DeleteSessionResponse resp;
  c.Check(c.stub()->DeleteSession(c.Ctx(req.name()).get(), req, &resp), "delete");
  c.Print(resp, "deleted " + req.name());
  return 0;
}

int ApplyCommand(Client& c, const Args& a) {
  const std::string what = Arg(a, 1, "water|fixative");
  pb::ApplySubstanceRequest req;
  if (what == "water")
    req.set_substance(pb::WATER);
  else if (what == "fixative")
    req.set_substance(pb::FIXATIVE);
  else
    Die("apply: water or fixative, not '" + what + "'");
  req.set_name(SessionName(Arg(a, 2, "NAME")));
  if (!a.Has("--region")) Die("apply: --region is required (e.g. --region all)");
  ParseRegion(a.Get("--region"), req.mutable_region());
  req.mutable_region()->set_falloff(Num(a.Get("--falloff", "0"), "--falloff"));
  req.set_amount(Num(a.Get("--amount", "1"), "--amount"));
  req.set_strength(Num(a.Get("--strength", "1"), "--strength"));
  pb::ApplySubstanceResponse resp;
  c.Check(c.stub()->ApplySubstance(c.Ctx(req.name()).get(), req, &resp), "apply");
  std::string hit;
  if (resp.has_brush()) {
    char at[96] = "";
    if (resp.brush().hit() != "none")
      std::snprintf(at, sizeof at, " at (%.3f, %.3f, %.3f)", resp.brush().point().x(),
                    resp.brush().point().y(), resp.brush().point().z());
    hit = " (brush hit " + resp.brush().hit() + at + ")";
  }
  c.Print(resp, what + ": " + std::to_string(resp.nodes_touched()) + " nodes, " +
                    std::to_string(resp.bonds_formed()) + " bonds formed, " +
                    std::to_string(resp.bonds()) + " bonds" + hit);
  return 0;
}

// The environment flags of `env`: only those given are set.
void ReadEnvironment(const Args& a, pb::Environment* e) {
  if (a.Has("--wind-speed"))
    e->mutable_wind()->set_speed(Num(a.Get("--wind-speed"), "--wind-speed"));
  if (a.Has("--wind-dir"))
    SetVec(Nums(a.Get("--wind-dir"), 3, "--wind-dir"), e->mutable_wind()->mutable_direction());
  if (a.Has("--gusts")) e->mutable_wind()->set_gust_amplitude(Num(a.Get("--gusts"), "--gusts"));
  if (a.Has("--turbulence"))
    e->mutable_wind()->set_turbulence(Num(a.Get("--turbulence"), "--turbulence"));
  if (a.Has("--humidity")) e->set_humidity(Num(a.Get("--humidity"), "--humidity"));
  if (a.Has("--temperature")) e->set_temperature(Num(a.Get("--temperature"), "--temperature"));
  if (a.Has("--gravity")) SetVec(Nums(a.Get("--gravity"), 3, "--gravity"), e->mutable_gravity());
  if (a.Has("--dryer")) e->mutable_dryer()->set_on(a.Get("--dryer") == "on");
  if (a.Has("--dryer-origin"))
    SetVec(Nums(a.Get("--dryer-origin"), 3, "--dryer-origin"),
           e->mutable_dryer()->mutable_origin());
  if (a.Has("--dryer-dir"))
    SetVec(Nums(a.Get("--dryer-dir"), 3, "--dryer-dir"), e->mutable_dryer()->mutable_direction());
  if (a.Has("--dryer-temperature"))
    e->mutable_dryer()->set_temperature(Num(a.Get("--dryer-temperature"), "--dryer-temperature"));
}

int EnvCommand(Client& c, const Args& a) {
  pb::SetEnvironmentRequest req;
  req.set_name(SessionName(Arg(a, 1, "NAME")));
  ReadEnvironment(a, req.mutable_environment());
  pb::SetEnvironmentResponse resp;
  c.Check(c.stub()->SetEnvironment(c.Ctx(req.name()).get(), req, &resp), "env");
  c.Print(resp, "environment set");
  return 0;
}

int HeadCommand(Client& c, const Args& a) {
  pb::SetHeadPoseRequest req;
  req.set_name(SessionName(Arg(a, 1, "NAME")));
  if (a.Has("--position"))
    SetVec(Nums(a.Get("--position"), 3, "--position"), req.mutable_position());
  if (a.Has("--axis")) SetVec(Nums(a.Get("--axis"), 3, "--axis"), req.mutable_rotation_axis());
  req.set_rotation_angle(Num(a.Get("--angle", "0"), "--angle"));
  pb::SetHeadPoseResponse resp;
  c.Check(c.stub()->SetHeadPose(c.Ctx(req.name()).get(), req, &resp), "head");
  c.Print(resp, "head pose set (the roots reach it over the next step)");
  return 0;
}

int StepCommand(Client& c, const Args& a) {
  const std::string name = SessionName(Arg(a, 1, "NAME"));
  const double dt = Num(a.Get("--dt", "0"), "--dt");
  pb::StepSessionResponse resp;
  if (a.Has("--seconds")) {
    pb::StepSessionRequest req;
    req.set_name(name);
    req.set_seconds(Num(a.Get("--seconds"), "--seconds"));
    req.set_dt(dt);
    c.Check(c.stub()->StepSession(c.Ctx(name).get(), req, &resp), "step");
  } else {
    const int frames = Int(a.Get("--frames", "1"), "--frames");
    if (frames < 1) Die("step: --frames must be at least 1");
    Step(c, name, frames, dt, &resp);
  }
  std::ostringstream o;
  o << name << " at t=" << resp.simulated_time() << " s (" << resp.steps() << " steps); last call:";
  for (const auto& st : resp.profile().stages()) o << " " << st.stage() << " " << st.ms() << " ms";
  c.Print(resp, o.str());
  return 0;
}

int RenderCommand(Client& c, const Args& a) {
  pb::RenderFrameRequest req;
  req.set_name(SessionName(Arg(a, 1, "NAME")));
  if (!a.Has("--out")) Die("render: -o FILE is required");
  ReadRenderOptions(a, req.mutable_options());
  pb::RenderFrameResponse resp;
  c.Check(c.stub()->RenderFrame(c.Ctx(req.name()).get(), req, &resp), "render");
  WriteFile(a.Get("--out"), resp.image());
  pb::RenderFrameResponse summary = resp;
  summary.clear_image();
  c.Print(summary, "wrote " + a.Get("--out") + " (" + std::to_string(resp.width()) + "x" +
                       std::to_string(resp.height()) + ", render " +
                       std::to_string(resp.timings().render_ms()) + " ms)");
  return 0;
}

int NodesCommand(Client& c, const Args& a) {
  pb::GetNodeStatesRequest req;
  req.set_name(SessionName(Arg(a, 1, "NAME")));
  req.set_wisp_start(Int(a.Get("--wisp-start", "0"), "--wisp-start"));
  req.set_wisp_count(Int(a.Get("--wisp-count", "1"), "--wisp-count"));
  pb::GetNodeStatesResponse resp;
  c.Check(c.stub()->GetNodeStates(c.Ctx(req.name()).get(), req, &resp), "nodes");
  std::ostringstream o;
  for (int n = 0; n < resp.wisp_count() * resp.nodes_per_wisp(); ++n)
    o << "wisp " << resp.wisp_start() + n / resp.nodes_per_wisp() << " node "
      << n % resp.nodes_per_wisp() << " global " << resp.global_positions(3 * n) << ","
      << resp.global_positions(3 * n + 1) << "," << resp.global_positions(3 * n + 2) << " radius "
      << resp.radius(n) << " wetness " << resp.wetness(n) << " fixative " << resp.fixative(n)
      << "\n";
  o << resp.bonds_size() << " bonds; next wisp " << resp.next_wisp_start();
  c.Print(resp, o.str());
  return 0;
}

int StreamCommand(Client& c, const Args& a) {
  pb::StreamFramesRequest req;
  req.set_name(SessionName(Arg(a, 1, "NAME")));
  if (!a.Has("--out")) Die("stream: -o DIR is required");
  const std::string dir = a.Get("--out");
  std::filesystem::create_directories(dir);
  ReadRenderOptions(a, req.mutable_options());
  req.set_max_frames(Int(a.Get("--frames", "30"), "--frames"));
  req.set_fps(Num(a.Get("--fps", "10"), "--fps"));
  auto ctx = c.Ctx(req.name(), 3600);
  auto reader = c.stub()->StreamFrames(ctx.get(), req);
  pb::StreamFramesResponse frame;
  int n = 0;
  Progress bar("stream");
  const char* ext = req.options().encoding() == pb::JPEG       ? "jpg"
                    : req.options().encoding() == pb::RAW_RGBA ? "rgba"
                                                               : "png";
  while (reader->Read(&frame)) {
    char file[64];
    std::snprintf(file, sizeof file, "/frame_%05d.%s", frame.frame(), ext);
    WriteFile(dir + file, frame.image().image());
    ++n;
    bar.Update(static_cast<double>(n) / std::max(1, req.max_frames()));
  }
  c.Check(reader->Finish(), "stream");
  pb::StreamFramesResponse summary;
  summary.set_frame(n);
  c.Print(summary, "wrote " + std::to_string(n) + " frames to " + dir);
  return 0;
}

int SnapshotCommand(Client& c, const Args& a) {
  const std::string verb = Arg(a, 1, "export|import");
  if (verb == "export") {
    pb::ExportSnapshotRequest req;
    req.set_name(SessionName(Arg(a, 2, "NAME")));
    if (!a.Has("--out")) Die("snapshot export: -o FILE is required");
    pb::ExportSnapshotResponse resp;
    c.Check(c.stub()->ExportSnapshot(c.Ctx(req.name()).get(), req, &resp), "snapshot export");
    WriteFile(a.Get("--out"), resp.snapshot());
    pb::ExportSnapshotResponse summary;
    c.Print(summary,
            "wrote " + a.Get("--out") + " (" + std::to_string(resp.snapshot().size()) + " bytes)");
  } else if (verb == "import") {
    pb::ImportSnapshotRequest req;
    req.set_snapshot(ReadFile(Arg(a, 2, "FILE")));
    req.set_session_id(a.Get("--id"));
    pb::ImportSnapshotResponse resp;
    c.Check(c.stub()->ImportSnapshot(c.Ctx().get(), req, &resp), "snapshot import");
    c.Print(resp, resp.session().name());
  } else {
    Die("snapshot: export or import, not '" + verb + "'");
  }
  return 0;
}

int ExportCommand(Client& c, const Args& a) {
  pb::ExportStrandsRequest req;
  req.set_name(SessionName(Arg(a, 1, "NAME")));
  if (!a.Has("--out")) Die("export: -o FILE is required");
  const std::string file = a.Get("--out");
  req.set_format(HairFormat(a.Get("--format"), file, "export: --format"));
  const std::string source = a.Get("--source", "rendered");
  if (source == "rendered")
    req.set_source(pb::STRAND_SOURCE_RENDERED);
  else if (source == "skeletons")
    req.set_source(pb::STRAND_SOURCE_SKELETONS);
  else
    Die("export: --source rendered or skeletons, not '" + source + "'");
  if (a.Has("--subdivisions")) req.set_subdivisions(Int(a.Get("--subdivisions"), "--subdivisions"));
  pb::ExportStrandsResponse resp;
  c.Check(c.stub()->ExportStrands(c.Ctx(req.name()).get(), req, &resp), "export");
  WriteFile(file, resp.file());
  pb::ExportStrandsResponse summary = resp;
  summary.clear_file();
  c.Print(summary, "wrote " + file + " (" + std::to_string(resp.strand_count()) + " strands, " +
                       std::to_string(resp.point_count()) + " points, " +
                       std::to_string(resp.file().size()) + " bytes)");
  return 0;
}

// ----- Batch jobs -----

std::string JobStateName(pb::Job::State s) {
  std::string name = pb::Job::State_Name(s);
  for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return name;
}

std::string Describe(const pb::Job& j) {
  std::ostringstream o;
  o << j.name() << "  " << JobStateName(j.state()) << "  " << j.frames_done() << "/"
    << j.spec().frames() << " frames, " << (j.frame_bytes() >> 10) << " KiB";
  if (!j.error_message().empty())
    o << "  " << hairsim::StatusCodeName(static_cast<grpc::StatusCode>(j.error_code())) << ": "
      << j.error_message();
  return o.str();
}

pb::Job GetJob(Client& c, const std::string& name) {
  pb::GetJobRequest req;
  req.set_name(name);
  pb::Job job;
  c.Check(c.stub()->GetJob(c.Ctx(name).get(), req, &job), "job");
  return job;
}

// Runs ffmpeg (Debian's) on DIR's frames into DIR/shot.mp4: H.264, even
// sizes (yuv420p needs them), at the job's frame rate.
void EncodeMp4(const std::string& dir, const pb::JobSpec& spec) {
  const double fps = spec.fps() == 0 ? 30.0 : spec.fps();
  const std::string ext = spec.render().encoding() == pb::JPEG ? "jpg" : "png";
  const std::string out = dir + "/shot.mp4";
  std::vector<std::string> args = {"ffmpeg",     "-y",
                                   "-v",         "error",
                                   "-framerate", std::to_string(fps),
                                   "-i",         dir + "/frame-%06d." + ext,
                                   "-vf",        "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                   "-c:v",       "libx264",
                                   "-pix_fmt",   "yuv420p",
                                   "-crf",       "18",
                                   out};
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, "ffmpeg", nullptr, nullptr, argv.data(), environ) != 0)
    Die("--mp4: cannot run ffmpeg (apt-get install ffmpeg)");
  int status = 0;
  if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    Die("--mp4: ffmpeg failed on " + dir + "/frame-%06d." + ext);
  std::cerr << "hairctl: wrote " << out << "\n";
}

// Frames of job `name` from `from` on into DIR (frame-000000.png ...), as
// they come when `follow`; then the job as it stands.
pb::Job FetchFrames(Client& c, const std::string& name, int from, bool follow,
                    const std::string& dir, int total) {
  std::filesystem::create_directories(dir);
  pb::ListJobFramesRequest req;
  req.set_name(name);
  req.set_start_frame(from);
  req.set_follow(follow);
  auto ctx = c.Ctx(name, 7 * 24 * 3600);  // a shot may take days
  auto reader = c.stub()->ListJobFrames(ctx.get(), req);
  Progress bar(name);
  pb::JobFrame frame;
  int next = from;
  while (reader->Read(&frame)) {
    char file[48];
    std::snprintf(file, sizeof file, "/frame-%06d.%s", frame.frame(),
                  frame.encoding() == pb::JPEG ? "jpg" : "png");
    WriteFile(dir + file, frame.image());
    next = frame.frame() + 1;
    bar.Update(static_cast<double>(next) / std::max(1, total));
  }
  const grpc::Status s = reader->Finish();
  if (!s.ok())
    c.Check(s, "frames (resume with: hairctl job-frames " + name + " -o " + dir + " --from " +
                   std::to_string(next) + " --follow)");
  return GetJob(c, name);
}

// The job done: its frames all fetched, else why not.
void CheckJobDone(Client& c, const pb::Job& job, const std::string& dir) {
  if (job.state() == pb::Job::SUCCEEDED) {
    c.Print(job, "wrote " + std::to_string(job.frames_done()) + " frames of " + job.name() +
                     " to " + dir);
    return;
  }
  Die(Describe(job));
}

int BatchCommand(Client& c, const Args& a) {
  const std::string path = Arg(a, 1, "JOB.yaml");
  if (!a.Has("--out") && !a.Has("--no-wait")) Die("batch: -o DIR is required (or --no-wait)");
  const std::string dir = a.Get("--out");
  pb::CreateJobRequest req;
  std::string error;
  const std::string spec_dir = std::filesystem::path(path).parent_path().string();
  if (!hairsim::JobSpecFromYaml(ReadFile(path), spec_dir.empty() ? "." : spec_dir,
                                req.mutable_spec(), &error))
    Die(path + ": " + error);
  req.set_job_id(a.Get("--id"));
  pb::Job job;
  c.Check(c.stub()->CreateJob(c.Ctx().get(), req, &job), "batch");
  std::cerr << "hairctl: " << job.name() << " submitted (" << job.spec().frames() << " frames)\n";
  if (a.Has("--no-wait")) {
    c.Print(job, job.name());
    return 0;
  }
  job = FetchFrames(c, job.name(), 0, true, dir, job.spec().frames());
  CheckJobDone(c, job, dir);
  if (a.Has("--mp4")) EncodeMp4(dir, job.spec());
  return 0;
}

int JobsCommand(Client& c, const Args& a) {
  pb::ListJobsRequest req;
  req.set_page_size(Int(a.Get("--page-size", "0"), "--page-size"));
  pb::ListJobsResponse resp;
  std::ostringstream o;
  do {
    req.set_page_token(resp.next_page_token());
    c.Check(c.stub()->ListJobs(c.Ctx().get(), req, &resp), "jobs");
    for (const auto& j : resp.jobs()) o << Describe(j) << "\n";
  } while (!resp.next_page_token().empty() && !c.json());
  std::string text = o.str();
  if (!text.empty()) text.pop_back();
  c.Print(resp, text.empty() ? "no jobs" : text);
  return 0;
}

int JobCommand(Client& c, const Args& a) {
  const pb::Job job = GetJob(c, JobName(Arg(a, 1, "NAME")));
  c.Print(job, Describe(job));
  return 0;
}

int CancelJobCommand(Client& c, const Args& a) {
  pb::CancelJobRequest req;
  req.set_name(JobName(Arg(a, 1, "NAME")));
  pb::Job job;
  c.Check(c.stub()->CancelJob(c.Ctx(req.name()).get(), req, &job), "cancel-job");
  c.Print(job, Describe(job));
  return 0;
}

int DeleteJobCommand(Client& c, const Args& a) {
  pb::DeleteJobRequest req;
  req.set_name(JobName(Arg(a, 1, "NAME")));
  pb::DeleteJobResponse resp;
  c.Check(c.stub()->DeleteJob(c.Ctx(req.name()).get(), req, &resp), "delete-job");
  c.Print(resp, "deleted " + req.name());
  return 0;
}

int JobFramesCommand(Client& c, const Args& a) {
  const std::string name = JobName(Arg(a, 1, "NAME"));
  if (!a.Has("--out")) Die("job-frames: -o DIR is required");
  const std::string dir = a.Get("--out");
  const pb::Job before = GetJob(c, name);
  const pb::Job job = FetchFrames(c, name, Int(a.Get("--from", "0"), "--from"), a.Has("--follow"),
                                  dir, before.spec().frames());
  if (a.Has("--mp4")) {
    CheckJobDone(c, job, dir);
    EncodeMp4(dir, job.spec());
  } else {
    c.Print(job, Describe(job));
  }
  return 0;
}

// 1 unless the server answers SERVING.
// Exits 0 when SERVING; with --answering, whenever the health service
// answers (a server restoring its sessions is NOT_SERVING, yet alive).
int HealthCommand(Client& c, const Args& a) {
  auto health = grpc::health::v1::Health::NewStub(c.channel());
  grpc::health::v1::HealthCheckRequest req;
  grpc::health::v1::HealthCheckResponse resp;
  c.Check(health->Check(c.Ctx("", 10).get(), req, &resp), "health");
  c.Print(resp, grpc::health::v1::HealthCheckResponse::ServingStatus_Name(resp.status()));
  return a.Has("--answering") || resp.status() == grpc::health::v1::HealthCheckResponse::SERVING
             ? 0
             : 1;
}

// ----- demo: the paper's figure 5 through the API -----

// The figure-5 scene's wind, as the core defines it (scenes.h), on session `name`.
void SetFigure5Wind(Client& c, const std::string& name) {
  pb::SetEnvironmentRequest env;
  env.set_name(name);
  const hairsim::WindDef wind = hairsim::Figure5Wind();
  auto* w = env.mutable_environment()->mutable_wind();
  SetVec({wind.direction.x(), wind.direction.y(), wind.direction.z()}, w->mutable_direction());
  w->set_speed(wind.speed);
  w->set_gust_amplitude(wind.gust_amplitude);
  w->set_gust_frequency(wind.gust_frequency);
  w->set_turbulence(wind.turbulence);
  w->set_seed(wind.seed);
  pb::SetEnvironmentResponse env_resp;
  c.Check(c.stub()->SetEnvironment(c.Ctx(name).get(), env, &env_resp), "demo env");
}

// A full dose of `substance` on all the hair of session `name`.
void SoakAll(Client& c, const std::string& name, pb::Substance substance) {
  pb::ApplySubstanceRequest ap;
  ap.set_name(name);
  ap.set_substance(substance);
  ap.set_amount(1.0);
  ap.set_strength(1.0);
  ap.mutable_region()->mutable_all();
  pb::ApplySubstanceResponse ap_resp;
  c.Check(c.stub()->ApplySubstance(c.Ctx(name).get(), ap, &ap_resp), "demo apply");
}

// Copies `one` into column `col` of `side` (three columns of one's size).
void PasteColumn(const hairsim::Image& one, int col, hairsim::Image* side) {
  if (side->rgba.empty()) {
    side->width = 3 * one.width;
    side->height = one.height;
    side->rgba.assign(static_cast<size_t>(side->width) * side->height * 4, 0);
  }
  for (int y = 0; y < one.height; ++y)
    std::copy_n(&one.rgba[static_cast<size_t>(y) * one.width * 4], one.width * 4,
                &side->rgba[(static_cast<size_t>(y) * side->width + col * one.width) * 4]);
}

// One figure-5 variant ("dry", "wet", "fixative"): a session in the wind,
// stepped `frames` frames and rendered into dir/VARIANT.png and column `col`
// of `side`. Returns the session's name.
std::string DemoVariant(Client& c, const std::string& variant, int frames, const std::string& dir,
                        int col, hairsim::Image* side) {
  const auto t0 = Clock::now();
  Args create;
  create.options["--preset"] = "figure5";
  const pb::Session s = Create(c, create);
  SetFigure5Wind(c, s.name());
  if (variant != "dry") SoakAll(c, s.name(), variant == "wet" ? pb::WATER : pb::FIXATIVE);
  pb::StepSessionResponse step;
  Step(c, s.name(), frames, 0, &step);
  const auto t1 = Clock::now();
  pb::RenderFrameRequest rr;
  rr.set_name(s.name());
  Args ro;
  ro.options["--view"] = "three-quarter";
  ro.options["--distance"] = "1.5";
  ReadRenderOptions(ro, rr.mutable_options());
  pb::RenderFrameResponse img;
  c.Check(c.stub()->RenderFrame(c.Ctx(s.name()).get(), rr, &img), "demo render");
  const std::string path = dir + "/" + variant + ".png";
  WriteFile(path, img.image());
  hairsim::Image one;
  if (!hairsim::DecodePng(img.image(), &one).ok()) Die("demo: the server's PNG does not decode");
  PasteColumn(one, col, side);
  const auto t2 = Clock::now();
  std::printf("demo %-8s %s: %d frames simulated in %.0f ms, rendered in %.0f ms -> %s\n",
              variant.c_str(), s.name().c_str(), frames,
              std::chrono::duration<double, std::milli>(t1 - t0).count(),
              std::chrono::duration<double, std::milli>(t2 - t1).count(), path.c_str());
  return s.name();
}

// Three sessions, dry | wet | fixative, side by side in DIR/figure5.png.
int DemoCommand(Client& c, const Args& a) {
  const std::string dir = a.Get("--out", "out/demo");
  const int frames = Int(a.Get("--frames", "90"), "--frames");
  std::filesystem::create_directories(dir);
  const char* variants[] = {"dry", "wet", "fixative"};
  std::vector<std::string> names;
  hairsim::Image side;
  for (const char* v : variants)
    names.push_back(DemoVariant(c, v, frames, dir, static_cast<int>(names.size()), &side));
  std::string png;
  if (!hairsim::EncodePng(side, 1, &png).ok()) Die("demo: cannot encode the side-by-side image");
  WriteFile(dir + "/figure5.png", png);
  std::printf("demo: wrote %s/figure5.png (dry | wet | fixative)\n", dir.c_str());
  for (const std::string& n : names) {
    pb::DeleteSessionRequest d;
    d.set_name(n);
    pb::DeleteSessionResponse dr;
    c.Check(c.stub()->DeleteSession(c.Ctx(n).get(), d, &dr), "demo delete");
  }
  return 0;
}

struct Command {
  const char* name;
  const char* usage;  // its arguments and flags, as --help shows them
  int (*run)(Client& c, const Args& a);
};

const Command kCommands[] = {
    {"create",
     "[--preset P] [--seed N] [--id ID] [--request-id R] [--wisps N] [--strands N]\n"
     "           [--interaction pairwise|volumetric]\n"
     "         | --groom-file F [--file-format hair|data|ply] [--scale M_PER_UNIT] [--up "
     "auto|x|y|z|-x|-y|-z]\n"
     "           [--strands N] [--nodes N]   real hair: F's strands in wisps of N\n"
     "         either with [--head-mesh M.obj|M.ply [--mesh-format obj|ply]]: a mesh head\n"
     "           (in the hair's units and up axis), and [--children N]: interpolated\n"
     "           children per wisp (default: as many as strands; 0 for a file's hair)",
     CreateCommand},
    {"list", "[--page-size N]", ListCommand},
    {"get", "NAME", GetCommand},
    {"delete", "NAME", DeleteCommand},
    {"apply",
     "water|fixative NAME --region SPEC [--amount A] [--strength S] [--falloff F]\n"
     "      SPEC: all | sphere:X,Y,Z,R | box:X0,Y0,Z0,X1,Y1,Z1 | half:PX,PY,PZ,NX,NY,NZ |\n"
     "            cone:OX,OY,OZ,DX,DY,DZ,ANGLE,RANGE | section:NAME | wisps:I,J,... |\n"
     "            brush:VIEW,X,Y,R (the point X,Y in [0,1] of a 640x480 frame of VIEW)",
     ApplyCommand},
    {"env",
     "NAME [--wind-speed S] [--wind-dir X,Y,Z] [--gusts A] [--turbulence T] [--humidity H]\n"
     "           [--temperature C] [--gravity X,Y,Z] [--dryer on|off] [--dryer-origin X,Y,Z]\n"
     "           [--dryer-dir X,Y,Z] [--dryer-temperature C]",
     EnvCommand},
    {"head", "NAME [--position X,Y,Z] [--axis X,Y,Z --angle RAD]", HeadCommand},
    {"step", "NAME (--frames N | --seconds S) [--dt DT]", StepCommand},
    {"render",
     "NAME -o FILE [--view V] [--distance D] [--width W] [--height H]\n"
     "         [--encoding png|jpeg|raw] [--quality Q] [--no-shadows] [--max-strand-stride K]\n"
     "         [--supersample K] [--transparent]",
     RenderCommand},
    {"nodes", "NAME [--wisp-start N] [--wisp-count N]", NodesCommand},
    {"stream", "NAME -o DIR --frames N [--fps F] [render options]", StreamCommand},
    {"snapshot", "export NAME -o FILE | snapshot import FILE [--id ID]", SnapshotCommand},
    {"export",
     "NAME -o FILE [--format hair|data|ply] [--source rendered|skeletons] [--subdivisions N]\n"
     "         the hair as a hair file (the format from FILE's extension by default)",
     ExportCommand},
    {"batch",
     "JOB.yaml -o DIR [--mp4] [--id ID] | --no-wait   a shot on the server (JobSpec's\n"
     "         fields in YAML): every frame into DIR as it comes, --mp4 DIR/shot.mp4 after",
     BatchCommand},
    {"jobs", "[--page-size N]", JobsCommand},
    {"job", "NAME", JobCommand},
    {"job-frames", "NAME -o DIR [--from N] [--follow] [--mp4]", JobFramesCommand},
    {"cancel-job", "NAME", CancelJobCommand},
    {"delete-job", "NAME   the job and its frames", DeleteJobCommand},
    {"health", "[--answering]   exit 0 when SERVING (--answering: when it answers at all)",
     HealthCommand},
    {"demo", "[-o DIR] [--frames N]   the paper's figure 5: dry, wet, fixative side by side",
     DemoCommand},
};

std::string Usage() {
  std::string u =
      "usage: hairctl [--server ADDR] [--tls-ca FILE [--tls-cert FILE --tls-key FILE]]\n"
      "               [--token TOKEN] [--json] COMMAND\n"
      "  --server ADDR    hairsimd's address (default 127.0.0.1:50051)\n"
      "  --tls-ca FILE    TLS, trusting this CA (PEM); without it, plaintext\n"
      "  --tls-cert FILE  our certificate, for a server that asks for one (mTLS)\n"
      "  --tls-key FILE   its key\n"
      "  --tls-server-name NAME  the name the server's certificate is for, if not ADDR's\n"
      "  --token TOKEN    the tenant's token (default $HAIRSIM_TOKEN)\n"
      "  --json           print the response as JSON\n"
      "  --help           this list\n"
      "every flag takes --flag value or --flag=value; commands:\n";
  for (const Command& c : kCommands) {
    u += std::string("  ") + c.name;
    if (*c.usage) u += std::string(" ") + c.usage;
    u += "\n";
  }
  return u;
}

// --name value and --name=value into options (switches take no value; -o
// is --out); the rest into positional.
Args ParseArgs(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    std::string s = argv[i];
    if (s == "-o") s = "--out";
    if (s.rfind("--", 0) != 0) {
      a.positional.push_back(s);
    } else if (const size_t eq = s.find('='); eq != std::string::npos) {
      a.options[s.substr(0, eq)] = s.substr(eq + 1);
    } else if (IsSwitch(s) || i + 1 >= argc) {
      a.options[s] = "";
    } else {
      a.options[s] = argv[++i];
    }
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  if (!hairsim::CpuRunsThisBuild()) return 1;
  const Args a = ParseArgs(argc, argv);
  if (a.Has("--help")) {  // asked for: to stdout, success
    std::cout << Usage();
    return 0;
  }
  if (a.positional.empty()) {
    std::cerr << Usage();
    return 2;
  }
  const std::string& name = a.positional[0];
  for (const Command& cmd : kCommands) {
    if (name != cmd.name) continue;
    Client c(ConnectionFromArgs(a));
    return cmd.run(c, a);
  }
  std::cerr << "hairctl: unknown command '" << name << "'\n" << Usage();
  return 2;
}
