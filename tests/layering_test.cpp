// The layering rules, checked on the source tree: sim/ is a library with no knowledge of the
// API, the server or their dependencies; ODE stays inside sim/physics' sources; GL and the image
// encoders inside sim/render's sources, on which the rest of sim/ does not depend; MPI inside
// server/mpi's sources.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace hexapod {
namespace {

namespace fs = std::filesystem;

struct Include {
  int line = 0;
  std::string path;  ///< as written, without the <> or ""
};

struct Rule {
  const char* description;
  std::regex files;      ///< relative paths the rule applies to
  std::regex forbidden;  ///< include paths those files must not include
};

const std::vector<Rule>& Rules() {
  static const std::vector<Rule> rules = {
      {"sim/ must not include boost, nlohmann, api or server", std::regex("sim/.*"),
       std::regex("(boost|nlohmann|api|server)/.*")},
      {"only sources under sim/physics/ may include ODE",
       std::regex("(?!sim/physics/.*\\.(cpp|cc)$).*"), std::regex("ode/.*")},
      {"only sources under sim/render/ may include GL or OSMesa (its headers expose no GL)",
       std::regex("(?!sim/render/.*\\.(cpp|cc)$).*"),
       std::regex("(GL/.*|EGL/.*|GLFW/.*|(?!sim/render/).*osmesa.*)", std::regex::icase)},
      {"nothing else in sim/ depends on sim/render", std::regex("sim/(?!render/).*"),
       std::regex("sim/render/.*")},
      {"only sim/render/ sources encode images (tests may decode)",
       std::regex("(?!sim/render/.*\\.(cpp|cc)$|tests/).*"),
       std::regex("(turbojpeg\\.h|png\\.h|jpeglib\\.h)")},
      {"only sources under server/mpi/ may include MPI (its headers expose no MPI)",
       std::regex("(?!server/mpi/.*\\.(cpp|cc)$).*"), std::regex("(mpio?\\.h|(openmpi|mpich)/.*)")},
  };
  return rules;
}

std::vector<Include> IncludesOf(std::istream& in) {
  static const std::regex directive(R"(^\s*#\s*include\s*[<"]([^>"]+)[>"])");
  std::vector<Include> out;
  std::string text;
  std::smatch m;
  for (int n = 1; std::getline(in, text); ++n) {
    if (std::regex_search(text, m, directive)) out.push_back({n, m[1]});
  }
  return out;
}

// Every C/C++ file of the project, relative to its root; skips hidden and build directories.
std::vector<fs::path> SourceFiles(const fs::path& root) {
  std::vector<fs::path> files;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    const std::string name = it->path().filename().string();
    if (it->is_directory() && (name.starts_with(".") || name.starts_with("build") ||
                               fs::exists(it->path() / "CMakeCache.txt"))) {
      it.disable_recursion_pending();
      continue;
    }
    static const std::regex source(R"(.*\.(cpp|cc|hpp|hh|h|ipp))");
    if (it->is_regular_file() && std::regex_match(name, source)) {
      files.push_back(fs::relative(it->path(), root));
    }
  }
  return files;
}

TEST(Layering, IncludeScannerFindsDirectives) {
  std::istringstream in(
      "// #include <not/this.h>\n#include <ode/ode.h>\n  #  include \"api/x.hpp\"\n");
  const std::vector<Include> inc = IncludesOf(in);
  ASSERT_EQ(inc.size(), 2u);
  EXPECT_EQ(inc[0].line, 2);
  EXPECT_EQ(inc[0].path, "ode/ode.h");
  EXPECT_EQ(inc[1].line, 3);
  EXPECT_EQ(inc[1].path, "api/x.hpp");
}

TEST(Layering, RulesMatchTheIntendedFiles) {
  const auto applies = [](int rule, const std::string& file, const std::string& include) {
    const Rule& r = Rules()[rule];
    return std::regex_match(file, r.files) && std::regex_match(include, r.forbidden);
  };
  EXPECT_TRUE(applies(0, "sim/engine/simulation.cpp", "nlohmann/json.hpp"));
  EXPECT_TRUE(applies(0, "sim/model/robot_spec.hpp", "server/cli/command.hpp"));
  EXPECT_FALSE(applies(0, "sim/model/robot_spec.hpp", "sim/physics/sensors.hpp"));
  EXPECT_FALSE(applies(0, "api/json_codec.hpp", "nlohmann/json.hpp"));
  EXPECT_TRUE(applies(1, "sim/physics/hexapod_world.hpp", "ode/ode.h"));
  EXPECT_TRUE(applies(1, "sim/engine/simulation.cpp", "ode/ode.h"));
  EXPECT_TRUE(applies(1, "server/main.cpp", "ode/ode.h"));
  EXPECT_FALSE(applies(1, "sim/physics/hexapod_world.cpp", "ode/ode.h"));
  EXPECT_TRUE(applies(2, "sim/engine/recorder.cpp", "GL/osmesa.h"));
  EXPECT_TRUE(applies(2, "server/main.cpp", "OSMesa.h"));
  EXPECT_FALSE(applies(2, "sim/render/offscreen.cpp", "GL/gl.h"));
  EXPECT_TRUE(applies(2, "sim/render/renderer.hpp", "GL/gl.h"));
  EXPECT_TRUE(applies(2, "tests/render/renderer_test.cpp", "GL/osmesa.h"));
  EXPECT_FALSE(applies(2, "server/cli/render_command.cpp", "sim/render/osmesa_renderer.hpp"));
  EXPECT_TRUE(applies(3, "sim/engine/simulation.hpp", "sim/render/scene.hpp"));
  EXPECT_FALSE(applies(3, "sim/render/scene.cpp", "sim/render/scene.hpp"));
  EXPECT_FALSE(applies(3, "server/cli/render_command.cpp", "sim/render/scene.hpp"));
  EXPECT_TRUE(applies(4, "server/cli/render_command.cpp", "turbojpeg.h"));
  EXPECT_TRUE(applies(4, "sim/render/image_codec.hpp", "png.h"));
  EXPECT_FALSE(applies(4, "sim/render/image_codec.cpp", "png.h"));
  EXPECT_FALSE(applies(4, "tests/render/codec_test.cpp", "turbojpeg.h"));
  EXPECT_TRUE(applies(5, "sim/experiments/evaluator.cpp", "mpi.h"));
  EXPECT_TRUE(applies(5, "server/jobs/remote.cpp", "mpi.h"));
  EXPECT_TRUE(applies(5, "server/mpi/mpi_session.hpp", "mpi.h"));
  EXPECT_TRUE(applies(5, "tests/mpi_test.cpp", "openmpi/mpi.h"));
  EXPECT_FALSE(applies(5, "server/mpi/mpi_session.cpp", "mpi.h"));
  EXPECT_FALSE(applies(5, "server/main.cpp", "server/mpi/mpi_session.hpp"));
}

TEST(Layering, SourceTreeFollowsTheRules) {
  const fs::path root = HEXAPOD_SOURCE_DIR;
  const std::vector<fs::path> files = SourceFiles(root);
  int sim_files = 0;
  for (const fs::path& rel : files) {
    const std::string file = rel.generic_string();
    sim_files += file.starts_with("sim/") ? 1 : 0;
    std::ifstream in(root / rel);
    ASSERT_TRUE(in) << "cannot read " << file;
    for (const Include& inc : IncludesOf(in)) {
      for (const Rule& rule : Rules()) {
        EXPECT_FALSE(std::regex_match(file, rule.files) &&
                     std::regex_match(inc.path, rule.forbidden))
            << file << ":" << inc.line << ": includes '" << inc.path << "': " << rule.description;
      }
    }
  }
  EXPECT_GT(sim_files, 10) << "the walk of " << root << " found too few files under sim/";
}

}  // namespace
}  // namespace hexapod
