// hairsim_flood: one CreateJob whose JobSpec holds MIB mebibytes of empty
// camera_path entries (two bytes each on the wire; tens of bytes each once
// decoded), sent as raw bytes so that this client never decodes it, with
// or without a token. Prints the answer's status code and message.
//   hairsim_flood ADDR MIB [TOKEN]
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "hairsim/status_name.h"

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

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: hairsim_flood ADDR MIB [TOKEN]\n");
    return 2;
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
  auto channel = grpc::CreateCustomChannel(argv[1], grpc::InsecureChannelCredentials(), args);
  grpc::GenericStub stub(channel);
  grpc::ClientContext ctx;
  if (argc > 3) ctx.AddMetadata("authorization", std::string("Bearer ") + argv[3]);
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  grpc::Slice slice(request);
  grpc::ByteBuffer send(&slice, 1), got;
  grpc::CompletionQueue cq;
  auto call = stub.PrepareUnaryCall(&ctx, "/hairsim.v1.HairSimulation/CreateJob", send, &cq);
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
