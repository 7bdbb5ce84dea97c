#!/usr/bin/env python3
"""layering_test.py — every #include in renderer/ and app/ against the layering rule (README, "Layout").

renderer/core <- io <- cpu <- gpu, and vk <- gpu; app/ may use all of renderer/, renderer/ never app/.
Only vk and gpu may include Vulkan; nothing under renderer/ includes GLFW or ImGui. Inside app/, main (the
dispatch) stands on the subcommands and they on cli, the shared command-line layer: cli includes none of
bench, demo, viewer or main; bench and viewer include cli; the demo includes cli and, of the viewer, only its
driver interface (app/viewer/driver.h); only the viewer includes GLFW. The link lines in
CMakeLists.txt enforce the same for symbols (diffenv_cpu_tests links without Vulkan); this test gives the
one-line reason when an include breaks the rule. Usage: layering_test.py SOURCE_DIR [--self-test].
"""
import os
import re
import sys

# folder -> the project folders it may include from
ALLOWED = {
    "renderer/core": {"renderer/core"},
    "renderer/io": {"renderer/core", "renderer/io"},
    "renderer/cpu": {"renderer/core", "renderer/io", "renderer/cpu"},
    "renderer/vk": {"renderer/vk"},
    "renderer/gpu": {"renderer/core", "renderer/io", "renderer/cpu", "renderer/vk", "renderer/gpu"},
}
# app/ folder -> the app/ folders (or single headers) it may include from; renderer/ is open to all of app/
APP_ALLOWED = {
    "app/cli": {"app/cli"},
    "app/bench": {"app/cli", "app/bench"},
    "app/viewer": {"app/cli", "app/viewer"},
    "app/demo": {"app/cli", "app/demo", "app/viewer/driver.h"},
    "app/main": {"app/cli", "app/bench", "app/viewer", "app/demo", "app/main"},
}
# system headers by family, and the folders that may include them
SYSTEM = {
    "Vulkan": (re.compile(r"^vulkan/"), {"renderer/vk", "renderer/gpu"}),
    "FFTW": (re.compile(r"^fftw3\.h$"), {"renderer/cpu"}),
    "glslang": (re.compile(r"^(glslang|SPIRV)/"), {"renderer/gpu"}),
    "OpenImageIO": (re.compile(r"^OpenImageIO/"), {"renderer/io"}),
    "tinygltf": (re.compile(r"^tiny_gltf\.h$"), {"renderer/io"}),
    "draco": (re.compile(r"^draco/"), {"renderer/io"}),
    "meshoptimizer": (re.compile(r"^meshoptimizer\.h$"), {"renderer/io"}),
    "GLFW": (re.compile(r"^GLFW/"), set()),
    "ImGui": (re.compile(r"^(imgui|backends/imgui)"), set()),
}
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def folder_of(path):
    parts = path.split("/")
    return "/".join(parts[:2]) if len(parts) > 2 else parts[0]


def check_file(rel, text):
    """The rule's violations in one file: a list of one-line messages."""
    errors = []
    here = folder_of(rel)
    top = rel.split("/")[0]
    for n, line in enumerate(text.splitlines(), 1):
        m = INCLUDE.match(line)
        if not m:
            continue
        name = m.group(2)
        where = "%s:%d" % (rel, n)
        if top == "renderer" and name.startswith("app/"):
            errors.append("%s: renderer/ includes %s (app/ is above renderer/)" % (where, name))
            continue
        if top == "renderer" and m.group(1) == '"' and name.startswith("renderer/"):
            target = folder_of(name)
            if target not in ALLOWED.get(here, set()):
                errors.append("%s: %s includes %s (%s may include only %s)" %
                              (where, here, name, here, ", ".join(sorted(ALLOWED.get(here, set())))))
        if top == "renderer":
            for family, (pattern, folders) in SYSTEM.items():
                if pattern.match(name) and here not in folders:
                    errors.append("%s: %s includes %s (%s only in %s)" %
                                  (where, here, name, family, ", ".join(sorted(folders)) or "app/"))
        if top == "app":
            allowed = APP_ALLOWED.get(here, set())
            if m.group(1) == '"' and name.startswith("app/") and folder_of(name) not in allowed and name not in allowed:
                errors.append("%s: %s includes %s (%s may include only %s of app/)" %
                              (where, here, name, here, ", ".join(sorted(allowed))))
            if SYSTEM["GLFW"][0].match(name) and here != "app/viewer":
                errors.append("%s: %s includes %s (GLFW only in app/viewer)" % (where, here, name))
    return errors


def self_test():
    bad = [("renderer/io/x.cpp", '#include "renderer/gpu/renderer.h"'),
           ("renderer/cpu/x.cpp", "#include <vulkan/vulkan.h>"),
           ("renderer/gpu/x.cpp", "#include <GLFW/glfw3.h>"),
           ("renderer/core/x.h", '#include "app/viewer/window.h"'),
           ("renderer/vk/x.cpp", '#include "renderer/io/environment.h"'),
           ("renderer/core/x.cpp", "#include <OpenImageIO/imageio.h>"),
           ("renderer/cpu/x.cpp", "#include <draco/mesh/mesh.h>"),
           ("app/cli/x.cpp", '#include "app/viewer/viewer.h"'),
           ("app/cli/x.h", '#include "app/bench/bench.h"'),
           ("app/cli/x.cpp", '#include "app/demo/demo.h"'),
           ("app/cli/x.cpp", '#include "app/main/dispatch.h"'),
           ("app/bench/x.cpp", '#include "app/viewer/viewer.h"'),
           ("app/viewer/x.cpp", '#include "app/demo/player.h"'),
           ("app/demo/x.cpp", '#include "app/viewer/session.h"'),
           ("app/demo/x.cpp", "#include <GLFW/glfw3.h>"),
           ("app/other/x.cpp", '#include "app/cli/settings.h"')]
    good = [("renderer/gpu/x.cpp", '#include "renderer/cpu/pyramid.h"\n#include <vulkan/vulkan.h>'),
            ("renderer/io/x.cpp", '#include "renderer/core/scene.h"\n#include <tiny_gltf.h>'),
            ("app/viewer/x.cpp", "#include <GLFW/glfw3.h>\n#include <imgui.h>\n#include \"app/cli/recipe.h\""),
            ("app/demo/x.cpp", '#include "app/viewer/driver.h"\n#include "app/cli/settings.h"\n#include "renderer/gpu/renderer.h"'),
            ("app/main/x.cpp", '#include "app/bench/bench.h"\n#include "app/demo/player.h"\n#include "app/viewer/viewer.h"')]
    ok = all(check_file(p, t) for p, t in bad) and not any(check_file(p, t) for p, t in good)
    print("self-test:", "ok" if ok else "FAILED")
    return ok


def main():
    root = sys.argv[1]
    if "--self-test" in sys.argv and not self_test():
        return 1
    errors, files = [], 0
    for top in ("renderer", "app"):
        for d, _, names in os.walk(os.path.join(root, top)):
            for n in sorted(names):
                if n.endswith((".h", ".cpp")):
                    p = os.path.join(d, n)
                    rel = os.path.relpath(p, root)
                    if top == "renderer" and folder_of(rel) not in ALLOWED:
                        errors.append("%s: outside the layer folders %s" % (rel, ", ".join(ALLOWED)))
                        continue
                    errors += check_file(rel, open(p, encoding="utf-8").read())
                    files += 1
    for e in errors:
        print("FAIL:", e)
    print("layering: %d files, %d violations" % (files, len(errors)))
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
