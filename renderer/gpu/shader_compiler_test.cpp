// shader_compiler_test.cpp — every shader in shaders/ compiles at run time; broken ones fail with a message.
#include "renderer/gpu/shader_compiler.h"

#include <filesystem>

#include <gtest/gtest.h>

namespace diffenv {
namespace {

namespace fs = std::filesystem;
constexpr uint32_t kSpirvMagic = 0x07230203u;

std::vector<std::string> sharedDir() { return {(fs::path(DIFFENV_SHADER_DIR) / "shared").string()}; }

TEST(ShaderCompiler, CompilesEveryShaderInTheTree) {
  int count = 0;
  for (const auto& e : fs::directory_iterator(DIFFENV_SHADER_DIR)) {
    if (!e.is_regular_file() || !stageOfPath(e.path().string())) continue;
    Result<std::vector<uint32_t>> r = compileShaderFile(e.path().string(), sharedDir());
    ASSERT_TRUE(r) << r.error();
    ASSERT_GT(r->size(), 5u);
    EXPECT_EQ((*r)[0], kSpirvMagic) << e.path();
    ++count;
  }
  EXPECT_GE(count, 6);  // scene, shade, background x2, present x2
}

TEST(ShaderCompiler, CompilesTheRendererSet) {
  Result<ShaderSet> r = compileShaderSet(DIFFENV_SHADER_DIR);
  ASSERT_TRUE(r) << r.error();
  EXPECT_FALSE(r->sceneVert.empty());
  EXPECT_FALSE(r->shadeFrag.empty());
  EXPECT_FALSE(r->backgroundVert.empty());
  EXPECT_FALSE(r->backgroundFrag.empty());
}

TEST(ShaderCompiler, BrokenShaderFailsWithTheLineInTheLog) {
  const std::string src =
      "#version 460\n"
      "layout(location = 0) out vec4 outColor;\n"
      "void main() {\n"
      "  outColor = vec4(undeclaredThing, 1.0);\n"
      "}\n";
  Result<std::vector<uint32_t>> r = compileGlsl(src, ShaderStage::Fragment, "broken.frag", {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("broken.frag"), std::string::npos) << r.error();
  EXPECT_NE(r.error().find("undeclaredThing"), std::string::npos) << r.error();
  EXPECT_NE(r.error().find(":4:"), std::string::npos) << r.error();  // the line number
}

TEST(ShaderCompiler, MissingIncludeFails) {
  const std::string src =
      "#version 460\n#extension GL_GOOGLE_include_directive : require\n#include \"no_such_file.glsl\"\nvoid main() {}\n";
  Result<std::vector<uint32_t>> r = compileGlsl(src, ShaderStage::Fragment, "inc.frag", sharedDir());
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("no_such_file.glsl"), std::string::npos) << r.error();
}

TEST(ShaderCompiler, IncludesResolveFromTheSharedFolder) {
  const std::string src =
      "#version 460\n#extension GL_GOOGLE_include_directive : require\n#include \"shading_params.h\"\n"
      "layout(location = 0) out vec4 o;\nvoid main() { o = vec4(float(DE_TONEMAP_CLAMP)); }\n";
  Result<std::vector<uint32_t>> r = compileGlsl(src, ShaderStage::Fragment, "inc.frag", sharedDir());
  ASSERT_TRUE(r) << r.error();
}

TEST(ShaderCompiler, UnknownExtensionAndMissingFileFail) {
  EXPECT_FALSE(stageOfPath("a.glsl"));
  Result<std::vector<uint32_t>> r = compileShaderFile("/nonexistent/x.frag", {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("/nonexistent/x.frag"), std::string::npos);
}

TEST(ShaderCompiler, FirstLinesCutsLongLogs) {
  EXPECT_EQ(firstLines("a\nb\nc\nd", 2), "a\nb\n...");
  EXPECT_EQ(firstLines("a\nb", 5), "a\nb");
}

}  // namespace
}  // namespace diffenv
