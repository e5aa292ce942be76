// kill -9 during a write (issue 18): for each kind of output (.tsfsl, .vtu, .vtm, an OpenFOAM case,
// tsfsl-render's images), a tool killed while its temporary is being written leaves the previous
// output byte for byte, and the next run of the same output leaves no temporary behind (it
// removes what the killed run left: formats/OutputTemporary.hpp).
//
// test_kill_during_write TSFSL_CONVERT TSFSL_RENDER
#include "support/MeshGenerators.hpp"
#include "support/ScratchDir.hpp"
#include "support/ToolRun.hpp"
#include "tsfsl/converters/OpenFoamWriter.hpp"

#include <filesystem>
#include <gtest/gtest.h>
#include <map>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using namespace tsfsl;

std::string gConvert, gRender;

bool isTemporary(const fs::path& p) {
    return p.filename().string().find(".tsfsl-tmp.") != std::string::npos;
}

// A temporary, or inside one (a .vtm's data directory is written as a temporary directory).
bool inTemporary(const fs::path& p) {
    for (const fs::path& part : p)
        if (isTemporary(part)) return true;
    return false;
}

// Every file under `dir` (or `dir` itself, a file) with its bytes.
std::map<std::string, std::string> contents(const fs::path& dir) {
    std::map<std::string, std::string> out;
    if (fs::is_regular_file(dir)) {
        out[dir.string()] = test::slurp(dir);
        return out;
    }
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file()) out[e.path().string()] = test::slurp(e.path());
    return out;
}

std::vector<std::string> temporaries(const fs::path& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (isTemporary(e.path())) out.push_back(e.path().string());
    return out;
}

// True once a file being written in `dir` (a temporary, or a file inside a temporary directory)
// whose path holds `of` holds bytes.
bool writing(const fs::path& dir, const std::string& of) {
    std::error_code ec;
    for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        if (!inTemporary(it->path()) || it->path().string().find(of) == std::string::npos) continue;
        std::error_code gone; // a temporary may go between listing and looking
        if (!fs::is_regular_file(it->path(), gone)) continue;
        const std::uintmax_t size = fs::file_size(it->path(), gone);
        if (!gone && size > 0) return true;
    }
    return false;
}

// A box of n³ hexahedra; the two cases differ in shape too, so their outputs (images
// included) differ.
fs::path makeCase(const fs::path& where, int n) {
    HexBoxOptions o;
    o.nx = o.ny = o.nz = n;
    o.hi = {1, 1, 1.0 + 0.02 * n};
    writeOpenFoam(makeHexBox(o), where);
    return where;
}

class KillDuringWrite : public ::testing::Test {
protected:
    void SetUp() override {
        small_ = makeCase(dir_.path() / "small", 2);
        big_ = makeCase(dir_.path() / "big", 30);
        out_ = dir_.path() / "out";
        fs::create_directories(out_);
    }

    // `write(input)` gives the tool and arguments writing the output from `input`. Writes the
    // output from the small case, kills a write of it from the big case while a temporary (one
    // whose name holds `during`) is being written, and checks the output and the next run.
    void check(const std::string& tool,
               const std::function<std::vector<std::string>(const fs::path&)>& write,
               const std::string& during = "") {
        const auto run = [&](const fs::path& input) {
            std::string args;
            for (const std::string& a : write(input))
                args += test::quoted(a) + " ";
            return test::runTool(tool, args);
        };
        const test::RunResult first = run(small_);
        ASSERT_EQ(first.exitCode, 0) << first.err;
        // the outputs, without what a temporary holds
        const auto outputs = [&] {
            std::map<std::string, std::string> files = contents(out_);
            std::erase_if(files, [](const auto& kv) { return inTemporary(kv.first); });
            return files;
        };
        auto before = outputs();
        ASSERT_FALSE(before.empty());

        // A slow start (ASan, a busy machine) may let a write finish before it is seen, and a
        // fast write may be renamed into place between the sight of its temporary and the kill
        // (the tool still running, e.g. in ASan's exit): the kill then finds no temporary left,
        // and the output is the new one, whole. Neither is a kill during the write: try again.
        bool killed = false;
        for (int attempt = 0; attempt < 10 && !killed; ++attempt) {
            killed = test::killWhen(tool, write(big_), [&] { return writing(out_, during); }) &&
                     !temporaries(out_).empty();
            if (!killed) { // it finished: put the previous output back
                ASSERT_EQ(run(small_).exitCode, 0);
                before = outputs(); // (a .tsfsl's metadata holds its timings: other bytes)
            }
        }
        ASSERT_TRUE(killed) << "no write was caught in progress";

        std::map<std::string, std::string> after = outputs();
        EXPECT_EQ(after.size(), before.size());
        for (const auto& [file, bytes] : before) {
            ASSERT_TRUE(after.count(file)) << file << " is gone";
            EXPECT_TRUE(after[file] == bytes) << file << " changed";
        }
        EXPECT_FALSE(temporaries(out_).empty()) << "the killed write left no temporary";

        const test::RunResult next = run(small_);
        EXPECT_EQ(next.exitCode, 0) << next.err;
        EXPECT_EQ(temporaries(out_), std::vector<std::string>{});
        EXPECT_EQ(contents(out_).size(), before.size());
    }

    test::ScratchDir dir_{"kill"};
    fs::path small_, big_, out_;
};

TEST_F(KillDuringWrite, Tsfsl) {
    const fs::path out = out_ / "mesh.tsfsl";
    check(gConvert, [&](const fs::path& in) {
        return std::vector<std::string>{in.string(), "-o", out.string(), "--overwrite", "-q"};
    });
}

TEST_F(KillDuringWrite, Vtu) {
    const fs::path out = out_ / "mesh.vtu";
    check(gConvert, [&](const fs::path& in) {
        return std::vector<std::string>{in.string(), "-o", out.string(), "--overwrite", "-q"};
    });
}

TEST_F(KillDuringWrite, Vtm) {
    const fs::path out = out_ / "mesh.vtm";
    check(gConvert, [&](const fs::path& in) {
        return std::vector<std::string>{in.string(), "-o", out.string(), "--overwrite", "-q"};
    });
}

TEST_F(KillDuringWrite, OpenFoamCase) {
    // killed while the faces file is written: points is written by then, and must not be in
    // place yet (the case's files are renamed together at the end); owner, neighbour, the
    // boundary and the field are still to come, so the kill lands well before that
    const fs::path out = out_ / "case";
    check(
        gConvert,
        [&](const fs::path& in) {
            return std::vector<std::string>{in.string(), "-o",          out.string(), "--to",
                                            "openfoam",  "--overwrite", "-q"};
        },
        ".faces.");
}

TEST_F(KillDuringWrite, Images) {
    // the .tsfsl files rendered: one from each case
    for (const fs::path& c : {small_, big_}) {
        const test::RunResult r = test::runTool(
            gConvert, test::quoted(c) + " -o " + test::quoted(c.string() + ".tsfsl") + " -q");
        ASSERT_EQ(r.exitCode, 0) << r.err;
    }
    const fs::path png = out_ / "image.png", pfm = out_ / "image.pfm";
    check(gRender, [&](const fs::path& in) {
        return std::vector<std::string>{in.string() + ".tsfsl",
                                        "-o",
                                        png.string(),
                                        "--pfm",
                                        pfm.string(),
                                        "--width",
                                        "1024",
                                        "--height",
                                        "1024"};
    });
}

} // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    if (argc != 3) {
        std::fprintf(stderr, "usage: test_kill_during_write TSFSL_CONVERT TSFSL_RENDER\n");
        return 2;
    }
    gConvert = fs::absolute(argv[1]).string();
    gRender = fs::absolute(argv[2]).string();
    return RUN_ALL_TESTS();
}
