// FieldInterpolation: cell-centred fields to point-centred ones.
//
// The ray caster's linear and mean-value sampling interpolate values at the vertices, while
// OpenFOAM (and most solvers) write one value per cell. cellToPointAverage makes the point values
// the way VTK's vtkCellDataToPointData does by default (ContributingCellOption All): each point
// gets the plain, unweighted average of the cells that use it.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <span>
#include <vector>

namespace tsfsl {

// The point-centred average of a cell-centred field: each point gets the mean of the values of
// the cells that use it (a vertex of any of a cell's faces), each cell counted once however many
// of its faces hold the point; component by component for vectors. Values are summed from the
// last cell to the first and divided by the count, VTK 9.1's order, so the results equal VTK's bit
// for bit; a point no cell uses gets 0, as in VTK. The result has the field's name, units and
// components, centring Point.
// Throws std::invalid_argument for a field that is not cell-centred, has fewer than one
// component or not nCells * components values, and for a mesh whose face vertices are out of
// range or whose face offsets disagree with its face list.
Field cellToPointAverage(const PolyMesh& mesh, const Field& cellField);

// Several fields at once (the cell -> point incidence is worked out once), in the given order.
// Same requirements and results as the one-field form.
std::vector<Field> cellToPointAverage(const PolyMesh& mesh,
                                      std::span<const Field* const> cellFields);

} // namespace tsfsl
