#include "io/gltf/atomic_file.h"

#include "io/gltf/model_error.h"
#include "core/atomic_file.h"

namespace handrig::io {

void WriteFileAtomically(const std::string& path, std::span<const uint8_t> bytes) {
  try {
    util::WriteFileAtomically(path, bytes);
  } catch (const util::AtomicWriteError& e) {
    throw ModelError(e.what());
  }
}

}  // namespace handrig::io
