// tinygltf_impl.cpp — tinygltf's implementation compiled into the fuzzers, so that libFuzzer's coverage and
// ASan/UBSan see inside it. The same tiny_gltf.h (Debian's 2.7.0) that libtinygltf.so was built from, with
// its defaults: nlohmann::json from the system, stb_image from libstb (images are captured, never decoded
// by tinygltf: see renderer/io/texture_decode.h).
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
