#include "tsfsl/assets/SurfaceFields.hpp"

#include "tsfsl/mesh/FieldInterpolation.hpp"

#include <cmath>
#include <stdexcept>

namespace tsfsl {

std::vector<Field> fieldsAtPoints(const PolyMesh& mesh, std::span<const std::string> names) {
    std::vector<const Field*> cellFields;
    std::vector<Field> out(names.size());
    for (std::size_t i = 0; i < names.size(); ++i) {
        const Field* f = mesh.findField(names[i]);
        if (f == nullptr) {
            std::string known;
            for (const Field& g : mesh.fields)
                known += (known.empty() ? "" : ", ") + g.name;
            throw std::invalid_argument("no field '" + names[i] +
                                        "'; the mesh has: " + (known.empty() ? "none" : known));
        }
        if (f->centring == FieldCentring::Point)
            out[i] = *f;
        else
            cellFields.push_back(f);
    }
    // (the cell -> point incidence once for all the cell fields)
    std::vector<Field> averaged = cellToPointAverage(mesh, cellFields);
    std::size_t next = 0;
    for (std::size_t i = 0; i < names.size(); ++i)
        if (mesh.findField(names[i])->centring == FieldCentring::Cell)
            out[i] = std::move(averaged[next++]);
    return out;
}

double shownValue(const SurfaceField& field, std::size_t i) {
    const auto c = static_cast<std::size_t>(field.components);
    if (c == 1) return field.values[i];
    double sq = 0;
    for (std::size_t k = 0; k < c; ++k)
        sq += field.values[c * i + k] * field.values[c * i + k];
    return std::sqrt(sq);
}

} // namespace tsfsl
