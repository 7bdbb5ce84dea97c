// reload_test.cpp — the shader watch sees edits, new and deleted files; recompiles only what they affect.
#include "app/viewer/reload.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "app/viewer/loader.h"

namespace diffenv {
namespace {

namespace fs = std::filesystem;

struct TempShaders {
  fs::path dir = fs::temp_directory_path() / ("diffenv-reload-test-" + std::to_string(::getpid()));
  TempShaders() {
    fs::remove_all(dir);
    fs::copy(DIFFENV_SHADER_DIR, dir, fs::copy_options::recursive);
  }
  ~TempShaders() { fs::remove_all(dir); }
  void append(const std::string& rel, const std::string& text) { std::ofstream(dir / rel, std::ios::app) << text; }
};

ShaderCache emptyCache() { return ShaderCache{}; }

TEST(ViewerReload, SeesEditsNewAndDeletedFiles) {
  TempShaders t;
  ShaderWatch w = createShaderWatch(t.dir.string());
  ASSERT_EQ(w.dir, t.dir.string());
  EXPECT_TRUE(pollShaderChanges(w, 1.0).empty());
  t.append("shade.frag", "\n// edited\n");
  EXPECT_TRUE(pollShaderChanges(w, 1.1).empty());  // polled less than 0.5 s ago
  std::vector<std::string> c = pollShaderChanges(w, 2.0);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0], "shade.frag");
  t.append("shared/kernel.glsl", "\n");
  c = pollShaderChanges(w, 3.0);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0], "shared/kernel.glsl");
  fs::remove(t.dir / "present.vert");
  c = pollShaderChanges(w, 4.0);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0], "present.vert");
  EXPECT_TRUE(createShaderWatch((t.dir / "nope").string()).dir.empty());
}

TEST(ViewerReload, RecompilesOnlyTheAffectedStages) {
  TempShaders t;
  Recompiled r = recompileChanged(t.dir.string(), {"present.frag"}, emptyCache());
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(r.present);
  EXPECT_FALSE(r.scene);
  EXPECT_FALSE(r.shaders.present.frag.empty());
  EXPECT_TRUE(r.shaders.scene.shadeFrag.empty());  // untouched
  r = recompileChanged(t.dir.string(), {"other.comp"}, emptyCache());
  EXPECT_FALSE(r.scene || r.present);
  ASSERT_EQ(r.ignored.size(), 1u);
  EXPECT_EQ(r.ignored[0], "other.comp");
  r = recompileChanged(t.dir.string(), {"shared/shading_params.h"}, emptyCache());
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(r.scene && r.present);
  EXPECT_FALSE(r.shaders.scene.shadeFrag.empty());
  EXPECT_FALSE(r.shaders.scene.backgroundVert.empty());
}

TEST(ViewerReload, ACompileErrorChangesNothing) {
  TempShaders t;
  ShaderCache current;
  current.scene.shadeFrag = {1, 2, 3};
  t.append("shade.frag", "\nnot glsl at all\n");
  Recompiled r = recompileChanged(t.dir.string(), {"shade.frag", "present.frag"}, current);
  EXPECT_NE(r.error.find("shade.frag"), std::string::npos) << r.error;
  EXPECT_FALSE(r.scene || r.present);
  EXPECT_EQ(r.shaders.scene.shadeFrag, current.scene.shadeFrag);
}

TEST(ViewerLoader, DroppedFilesGoToTheRightLoader) {
  EXPECT_EQ(kindOfPath("/a/b/Model.GLB"), "model");
  EXPECT_EQ(kindOfPath("scene.gltf"), "model");
  EXPECT_EQ(kindOfPath("sky.hdr"), "env");
  EXPECT_EQ(kindOfPath("sky.exr"), "env");
  EXPECT_EQ(kindOfPath("notes.txt"), "env");  // the environment loader says why it is not one
}

}  // namespace
}  // namespace diffenv
