// hairsim_flood: calls that cost a server more than they cost the client.
//   hairsim_flood ADDR MIB [TOKEN]: one CreateJob whose JobSpec holds MIB
//     mebibytes of empty camera_path entries (two bytes each on the wire;
//     tens of bytes each once decoded), sent as raw bytes so that this
//     client never decodes them, with or without a token.
//   hairsim_flood ADDR --stall-upload SECONDS [TOKEN]: an UploadGroom that
//     sends its first message and then nothing for SECONDS.
// Prints the answer's status code and message. HAIRSIM_FLOOD_METHOD names
// another method for the raw message (the bytes mean nothing to it: the
// point is what is refused before they are read); HAIRSIM_FLOOD_CA, a CA's
// PEM file, makes the channel TLS.
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "hairsim/status_name.h"
#include "hairsim/v1/hairsim.grpc.pb.h"

namespace {

// A varint's bytes.
std::string Varint(uint64_t v) {
  std::string out;
  do {
    const uint8_t b = v & 0x7f;
    v >>= 7;
    out.push_back(static_cast<char>(v ? b | 0x80 : b));
  } while (v);
  return out;
}

// An upload that stalls after its first message; the server's answer.
grpc::Status StallUpload(const std::string& addr, int seconds, const char* token) {
  auto stub = hairsim::v1::HairSimulation::NewStub(
      grpc::CreateChannel(addr, grpc::InsecureChannelCredentials()));
  grpc::ClientContext ctx;
  if (token != nullptr) ctx.AddMetadata("authorization", std::string("Bearer ") + token);
  hairsim::v1::CreateSessionResponse resp;
  auto writer = stub->UploadGroom(&ctx, &resp);
  hairsim::v1::UploadGroomRequest first;
  first.mutable_session()->mutable_groom()->mutable_file()->set_format(
      hairsim::v1::HAIR_FILE_FORMAT_DATA);
  first.set_chunk(std::string(4, '\0'));
  writer->Write(first);
  std::this_thread::sleep_for(std::chrono::seconds(seconds));
  writer->WritesDone();
  return writer->Finish();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: hairsim_flood ADDR MIB [TOKEN] | ADDR --stall-upload S [TOKEN]\n");
    return 2;
  }
  if (std::string(argv[2]) == "--stall-upload") {
    const grpc::Status s = StallUpload(argv[1], std::atoi(argv[3]), argc > 4 ? argv[4] : nullptr);
    std::printf("%s: %s\n", hairsim::StatusCodeName(s.error_code()), s.error_message().c_str());
    return 0;
  }
  const size_t bytes = std::strtoull(argv[2], nullptr, 10) << 20;
  // JobSpec.camera_path = 7 (a message): tag (7 << 3 | 2), length 0.
  const size_t entries = bytes / 2;
  // CreateJobRequest.spec = 1.
  std::string request(1, '\x0a');
  request += Varint(2 * entries);
  const size_t head = request.size();
  request.resize(head + 2 * entries);
  for (size_t k = 0; k < entries; ++k)
    request[head + 2 * k] = '\x3a', request[head + 2 * k + 1] = 0;
  grpc::ChannelArguments args;
  args.SetMaxSendMessageSize(-1);
  std::shared_ptr<grpc::ChannelCredentials> creds = grpc::InsecureChannelCredentials();
  if (const char* ca = std::getenv("HAIRSIM_FLOOD_CA")) {
    std::ifstream f(ca);
    std::stringstream pem;
    pem << f.rdbuf();
    grpc::SslCredentialsOptions o;
    o.pem_root_certs = pem.str();
    creds = grpc::SslCredentials(o);
  }
  const char* method = std::getenv("HAIRSIM_FLOOD_METHOD");
  auto channel = grpc::CreateCustomChannel(argv[1], creds, args);
  grpc::GenericStub stub(channel);
  grpc::ClientContext ctx;
  if (argc > 3) ctx.AddMetadata("authorization", std::string("Bearer ") + argv[3]);
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  grpc::Slice slice(request);
  grpc::ByteBuffer send(&slice, 1), got;
  grpc::CompletionQueue cq;
  auto call = stub.PrepareUnaryCall(
      &ctx, std::string("/hairsim.v1.HairSimulation/") + (method ? method : "CreateJob"), send,
      &cq);
  call->StartCall();
  grpc::Status status;
  call->Finish(&got, &status, reinterpret_cast<void*>(1));
  void* tag = nullptr;
  bool ok = false;
  cq.Next(&tag, &ok);
  std::printf("%s: %s\n", hairsim::StatusCodeName(status.error_code()),
              status.error_message().c_str());
  return 0;
}
