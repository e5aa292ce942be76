// What tsfsl-view's window shows: a frame's image stretched over the window (the low-quality
// frames are smaller than the window), and line overlays drawn over it in the frame's projection
// (brick boxes, the boundary wireframe). Needs a current GlContext; draws into the default
// framebuffer.
#pragma once

#include "tsfsl/viewer/GpuRayCaster.hpp"

#include <array>
#include <cstdint>
#include <span>

namespace tsfsl::viewer {

class FrameDisplay {
public:
    FrameDisplay();
    ~FrameDisplay();
    FrameDisplay(const FrameDisplay&) = delete;
    FrameDisplay& operator=(const FrameDisplay&) = delete;

    // Clears the window (windowWidth x windowHeight pixels) and draws an RGB image (3 floats per
    // pixel in [0, 1], rows from the top) over all of it.
    void showImage(int windowWidth, int windowHeight, int width, int height,
                   std::span<const float> rgb);

    // A set of line segments (world coordinates, 6 doubles per segment), uploaded once.
    class Lines {
    public:
        explicit Lines(std::span<const double> segments);
        ~Lines();
        Lines(const Lines&) = delete;
        Lines& operator=(const Lines&) = delete;
        [[nodiscard]] std::size_t segments() const { return count_; }

    private:
        friend class FrameDisplay;
        std::uint32_t vao_ = 0, buffer_ = 0;
        std::size_t count_ = 0;
    };
    // Draws `lines` over the image as `view` projects them (the frame's camera).
    void drawLines(const Lines& lines, const GpuView& view, std::array<float, 3> color);

private:
    std::uint32_t imageProgram_ = 0, lineProgram_ = 0, texture_ = 0, vao_ = 0;
};

} // namespace tsfsl::viewer
