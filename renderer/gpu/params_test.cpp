// params_test.cpp — the parameter blocks of the real shaders, as glslang lays them out (std140 uniform
// buffers, std430 push constants), against the C++ layout of the same structs (shaders/shared/shading_params.h),
// member by member: the static_asserts there check the 16-byte rule, this checks the offsets themselves.
#include <gtest/gtest.h>

#include <cstddef>
#include <map>
#include <set>
#include <string>

#include "renderer/gpu/shader_compiler.h"
#include "shading_params.h"

namespace diffenv {
namespace {

struct CppMember {
  const char* type;
  const char* name;
  size_t offset;
};
#define DE_MEMBER(T, m) \
  { #T, #m, offsetof(gpu::T, m) }
// Every member of every block struct: a member added to shading_params.h needs its line here (the test
// fails naming it otherwise).
const CppMember kMembers[] = {
    DE_MEMBER(FrameParams, viewProj), DE_MEMBER(FrameParams, invViewProj), DE_MEMBER(FrameParams, cameraPos),
    DE_MEMBER(FrameParams, env),      DE_MEMBER(FrameParams, roughness),   DE_MEMBER(FrameParams, sampling),
    DE_MEMBER(FrameParams, flags),    DE_MEMBER(FrameParams, envRotation), DE_MEMBER(PyramidParams, info),
    DE_MEMBER(PyramidParams, rect),   DE_MEMBER(PyramidParams, level),     DE_MEMBER(PyramidParams, node),
    DE_MEMBER(PrefilterParams, rect), DE_MEMBER(PrefilterParams, kernel),  DE_MEMBER(PrefilterParams, source),
    DE_MEMBER(DrawParams, material),  DE_MEMBER(DrawParams, center),       DE_MEMBER(DrawParams, frame),
};
#undef DE_MEMBER

// The GLSL blocks: each holds one struct of shading_params.h under an instance name.
struct CppBlock {
  const char* type;
  const char* instance;
  size_t size;
};
const std::map<std::string, CppBlock> kBlocks = {
    {"FrameBlock", {"FrameParams", "frame", sizeof(gpu::FrameParams)}},
    {"PyramidBlock", {"PyramidParams", "pyramid", sizeof(gpu::PyramidParams)}},
    {"PrefilterBlock", {"PrefilterParams", "level", sizeof(gpu::PrefilterParams)}},
    {"DrawBlock", {"DrawParams", "draw", sizeof(gpu::DrawParams)}},
};

const CppMember* findMember(const std::string& type, const std::string& name) {
  for (const CppMember& m : kMembers)
    if (type == m.type && name == m.name) return &m;
  return nullptr;
}

TEST(ShadingParams, GlslangOffsetsMatchTheCppStructs) {
  const std::string dir = DIFFENV_SHADER_DIR;
  std::set<std::string> blocksSeen, membersSeen;
  for (const char* file : {"scene.vert", "shade.frag", "background.vert", "background.frag", "prefilter.comp"}) {
    Result<std::vector<ReflectedBlock>> r = reflectShaderBlocks(dir + "/" + file, {dir + "/shared"});
    ASSERT_TRUE(r) << r.error();
    for (const ReflectedBlock& b : *r) {
      auto it = kBlocks.find(b.name);
      if (it == kBlocks.end()) continue;  // not a shading_params.h block (present.frag's own push constants)
      const CppBlock& cpp = it->second;
      blocksSeen.insert(b.name);
      EXPECT_EQ(size_t(b.size), cpp.size) << file << ": " << b.name << " size";
      const std::string prefix = std::string(cpp.instance) + ".";
      for (const ReflectedBlock::Member& m : b.members) {
        ASSERT_EQ(m.name.rfind(prefix, 0), 0u) << file << ": " << b.name << " member " << m.name;
        std::string name = m.name.substr(prefix.size());
        name = name.substr(0, name.find('['));  // rect[0]: the array itself
        const CppMember* c = findMember(cpp.type, name);
        ASSERT_NE(c, nullptr) << file << ": " << cpp.type << "." << name << " is not in this test's table";
        EXPECT_EQ(size_t(m.offset), c->offset) << file << ": " << cpp.type << "." << name << " offset";
        membersSeen.insert(std::string(cpp.type) + "." + name);
      }
    }
  }
  EXPECT_EQ(blocksSeen.size(), kBlocks.size()) << "a block of shading_params.h is in none of the shaders";
  for (const CppMember& m : kMembers)
    EXPECT_TRUE(membersSeen.count(std::string(m.type) + "." + m.name)) << m.type << "." << m.name << " never reflected";
}

// What the test above relies on: the reflection reports std140 offsets, not packed ones (a float before a
// vec4 leaves 12 bytes of padding, which a C++ struct of float + glm::vec4 would not).
TEST(ShadingParams, ReflectionReportsStd140Offsets) {
  const std::string path = ::testing::TempDir() + "params_probe.frag";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(
        "#version 460\n"
        "layout(std140, set = 0, binding = 0) uniform Probe { float a; vec4 b; vec2 c; float d; } probe;\n"
        "layout(location = 0) out vec4 o;\n"
        "void main() { o = probe.b + vec4(probe.a + probe.c.x + probe.d); }\n",
        f);
    std::fclose(f);
  }
  Result<std::vector<ReflectedBlock>> r = reflectShaderBlocks(path, {});
  ASSERT_TRUE(r) << r.error();
  ASSERT_EQ(r->size(), 1u);
  std::map<std::string, int> offsets;
  for (const ReflectedBlock::Member& m : r->front().members) offsets[m.name] = m.offset;
  EXPECT_EQ(offsets["Probe.a"], 0);
  EXPECT_EQ(offsets["Probe.b"], 16);  // not 4: std140 aligns a vec4 to 16 bytes
  EXPECT_EQ(offsets["Probe.c"], 32);
  EXPECT_EQ(offsets["Probe.d"], 40);
  EXPECT_EQ(r->front().size, 44);  // the data size: up to the end of d, no padding to 16 after it
}

}  // namespace
}  // namespace diffenv
