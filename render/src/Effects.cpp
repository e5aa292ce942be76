#include "tsfsl/render/Effects.hpp"

namespace tsfsl::render {

std::string_view opticalModelName(OpticalModel m) {
    switch (m) {
    case OpticalModel::Dvr:
        return "dvr";
    case OpticalModel::ShadedCellFaces:
        return "shaded-cell-faces";
    case OpticalModel::SmoothIso:
        return "smooth-iso";
    case OpticalModel::Iso:
        return "iso";
    }
    return "?";
}

std::string_view boundaryStyleName(BoundaryStyle b) {
    switch (b) {
    case BoundaryStyle::None:
        return "none";
    case BoundaryStyle::Silhouette:
        return "silhouette";
    case BoundaryStyle::ShadedBackface:
        return "shaded-backface";
    case BoundaryStyle::Surface:
        return "surface";
    }
    return "?";
}

} // namespace tsfsl::render
