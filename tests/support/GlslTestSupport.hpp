// Helpers of the GL tests that run a GLSL copy against its C++ original (test_glsl_*.cpp): buffer
// packing, the mutants' text replacement and the `precise` text check.
#pragma once

#include "ExitCodes.hpp"
#include "tsfsl/viewer/GlContext.hpp"
#include "tsfsl/viewer/GlError.hpp"
#include "tsfsl/viewer/ShaderProgram.hpp"
#include "tsfsl/viewer/Shaders.hpp"
#include "tsfsl/viewer/StorageBuffer.hpp"

#include <cstdint>
#include <cstring>
#include <gtest/gtest.h>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace tsfsl::test::glsl {

// A vector's bytes as 32-bit words, for a StorageBuffer (doubles: two words each).
template <class T> std::vector<std::uint32_t> asWords(const std::vector<T>& v) {
    std::vector<std::uint32_t> w(v.size() * sizeof(T) / 4);
    std::memcpy(w.data(), v.data(), w.size() * 4);
    return w;
}

// `text` with `from` replaced by `to` (every occurrence if `all`); false if `from` is not there,
// so that a renamed line does not leave a mutant silently unmutated.
inline bool replaceText(std::string& text, const std::string& from, const std::string& to,
                        bool all) {
    std::size_t at = text.find(from);
    if (at == std::string::npos) return false;
    while (at != std::string::npos) {
        text.replace(at, from.size(), to);
        at = all ? text.find(from, at + to.size()) : std::string::npos;
    }
    return true;
}

// The lines of `glsl` that declare a double or dvec3 local with an initialiser without
// `precise`, or call fma(): what would let a compiler that fuses break the C++'s rounding (see
// RayFaceIntersection.glsl).
inline std::vector<std::string> impreciseLines(const std::string& glsl) {
    std::vector<std::string> bad;
    std::istringstream in(glsl);
    for (std::string line; std::getline(in, line);) {
        const std::string code = line.substr(0, line.find("//"));
        const std::size_t first = code.find_first_not_of(' ');
        if (first == std::string::npos) continue;
        const std::string s = code.substr(first);
        const bool declares = s.starts_with("double ") || s.starts_with("dvec3 ");
        if ((declares && s.find(" = ") != std::string::npos) || s.find("fma(") != std::string::npos)
            bad.push_back(line);
    }
    return bad;
}

// What a test kernel (one invocation per job, local_size_x = 64) reads and where: the bricks'
// words at kWordsBinding and positions at kPositionsBinding, the jobs' words and ray doubles, and
// the bindings of its per-job result words and result doubles.
struct JobKernel {
    const char* name;
    std::vector<viewer::ShaderSource> parts;
    std::uint32_t jobsBinding, raysBinding, resultsBinding, valuesBinding;
    std::size_t resultWords, resultValues; // per job
};
struct JobResults {
    std::vector<std::uint32_t> words; // resultWords per job
    std::vector<double> values;       // resultValues per job
};

// Runs `kernel` on `nJobs` jobs and reads back what it wrote.
inline JobResults runJobKernel(const JobKernel& kernel, const std::vector<std::uint32_t>& words,
                               const std::vector<double>& positions,
                               const std::vector<std::uint32_t>& jobWords,
                               const std::vector<double>& rays, std::size_t nJobs) {
    const viewer::ShaderProgram program = viewer::ShaderProgram::compute(kernel.name, kernel.parts);
    const viewer::StorageBuffer wordsBuffer(words);
    const viewer::StorageBuffer positionsBuffer(asWords(positions));
    const viewer::StorageBuffer jobsBuffer(jobWords);
    const viewer::StorageBuffer raysBuffer(asWords(rays));
    const viewer::StorageBuffer results(nJobs * kernel.resultWords);
    const viewer::StorageBuffer values(nJobs * kernel.resultValues * 2);
    wordsBuffer.bind(viewer::kWordsBinding);
    positionsBuffer.bind(viewer::kPositionsBinding);
    jobsBuffer.bind(kernel.jobsBinding);
    raysBuffer.bind(kernel.raysBinding);
    results.bind(kernel.resultsBinding);
    values.bind(kernel.valuesBinding);
    program.dispatch(static_cast<std::uint32_t>((nJobs + 63) / 64));
    JobResults out;
    out.words = results.read();
    const std::vector<std::uint32_t> v = values.read();
    out.values.resize(v.size() / 2);
    std::memcpy(out.values.data(), v.data(), out.values.size() * 8);
    return out;
}

// The main of a GL test: the context first, so that a test that cannot get one fails with the
// reason on one line (exit kExitBadInput) and never skips; then every test.
inline int runWithGlContext(int argc, char** argv, const char* test) {
    ::testing::InitGoogleTest(&argc, argv);
    std::unique_ptr<viewer::GlContext> context;
    try {
        context = std::make_unique<viewer::GlContext>();
    } catch (const viewer::GlError& e) {
        std::cerr << test << ": " << e.what() << "\n";
        return tools::kExitBadInput;
    }
    std::cout << "GL_VERSION " << context->version() << "; GL_RENDERER " << context->renderer()
              << "\n";
    return RUN_ALL_TESTS();
}

} // namespace tsfsl::test::glsl
