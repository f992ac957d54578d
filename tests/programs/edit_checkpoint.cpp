// Edits one value of a checkpoint's state and sums the file again, as someone editing a
// checkpoint by hand would: the checksum then passes, and only the program's own checks stand
// between the edited value and the run.
//   edit_checkpoint SOURCE LIKE OUT WIDTH VALUE
// The value edited is the first one where the states of SOURCE and LIKE (the same run with one
// flag changed, e.g. --n 300 and --n 301) differ; it becomes VALUE, a WIDTH-byte (4 or 8)
// little-endian integer, in OUT.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include <granlayer/checkpoint/checkpoint_file.hpp>

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: edit_checkpoint SOURCE LIKE OUT WIDTH VALUE\n");
    return 2;
  }
  try {
    granlayer::CheckpointContents source = granlayer::read_checkpoint_file(argv[1]);
    const granlayer::CheckpointContents like = granlayer::read_checkpoint_file(argv[2]);
    const int width = std::stoi(argv[4]);
    const long long value = std::stoll(argv[5]);
    std::size_t at = 0;
    while (at < source.state.size() && at < like.state.size() && source.state[at] == like.state[at]) ++at;
    if ((width != 4 && width != 8) || at + std::size_t(width) > source.state.size()) {
      std::fprintf(stderr, "edit_checkpoint: no value of %d bytes to edit at %zu\n", width, at);
      return 2;
    }
    if (width == 4) {
      const std::int32_t v = std::int32_t(value);
      std::memcpy(source.state.data() + at, &v, sizeof v);
    } else {
      const std::int64_t v = value;
      std::memcpy(source.state.data() + at, &v, sizeof v);
    }
    granlayer::write_checkpoint_file(argv[3], source);
    std::printf("edited the %d bytes at %zu of the state\n", width, at);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "edit_checkpoint: %s\n", error.what());
    return 2;
  }
  return 0;
}
