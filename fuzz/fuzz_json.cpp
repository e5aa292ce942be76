// Fuzz target: the JSON inputs of the renderers, the first byte picking which: even a transfer
// function (render/TransferFunction: --transfer), odd a scene file (tools/render-common/SceneFile:
// --scene).
#include "FuzzInput.hpp"
#include "SceneFile.hpp"
#include "tsfsl/render/TransferFunction.hpp"

#include <cstdint>
#include <exception>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto [which, rest] = tsfsl::fuzz::choose(data, size);
    try {
        if (which % 2 == 0) {
            const std::string_view text(reinterpret_cast<const char*>(rest.data()), rest.size());
            const auto tf =
                tsfsl::render::TransferFunction::fromJsonText(text, "fuzz", 0.0, 1.0, 1.0);
            (void)tf(0.5);
        } else {
            (void)tsfsl::tools::readSceneFile(
                tsfsl::fuzz::writeFile(tsfsl::fuzz::scratchDir() / "scene.json", rest));
        }
    } catch (const std::exception&) {
    }
    return 0;
}
