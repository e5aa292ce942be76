// The mesh's fields on asset surfaces: the values a surface carries at its points, from which the
// files colour it (a colour map over a window) and keep its raw values (glTF's custom attributes).
// A surface interpolates point values, so every field is taken at the mesh's points first: a point
// field as it is, a cell field averaged to the points as VTK's vtkCellDataToPointData does
// (FieldInterpolation.hpp), which is what ParaView shows on a boundary after Cell Data to Point
// Data.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <span>
#include <string>
#include <vector>

namespace tsfsl {

// One field on one surface: per point of the surface, `components` values interleaved.
struct SurfaceField {
    std::string name;
    int components = 1;
    std::vector<double> values;
    std::string units;                             // as the mesh's field says, "" if unknown
    FieldCentring centring = FieldCentring::Point; // of the mesh's field it comes from
};

// The mesh's fields `names` at its points, in the order named, each with its name, units and
// components and centring Point (a cell field averaged to the points).
// Throws std::invalid_argument for a name the mesh has no field of, naming the fields it has.
[[nodiscard]] std::vector<Field> fieldsAtPoints(const PolyMesh& mesh,
                                                std::span<const std::string> names);

// The scalar a colour map shows of point `i`'s value: the value, or a vector's magnitude (as
// ParaView colours vectors by default).
[[nodiscard]] double shownValue(const SurfaceField& field, std::size_t i);

} // namespace tsfsl
