// Cell volumes of a VTK unstructured grid as VTK itself sees the cells, for the VTU writer tests:
//  * `quality`: vtkMeshQuality's volume measure (verdict) for tetrahedra and hexahedra, 0 for the
//    others (VTK 9.1 has no volume measure for pyramids and wedges, none for polyhedra); signed:
//    a point order VTK does not expect gives a negative or wrong volume;
//  * `size`: vtkCellSizeFilter's volume (tetrahedra directly, other cells through VTK's own
//    triangulation of them into tetrahedra), signed as well;
//  * `faces`: the divergence theorem over the faces VTK defines for the cell (vtkCell::GetFace: its
//    face tables for standard cells, the face stream for polyhedra), each face as a fan about its
//    vertex mean. Exact for planar faces; inside-out faces give a negative volume.
#pragma once

#include "tsfsl/math/Vec3.hpp"

#include <vector>
#include <vtkCell.h>
#include <vtkCellData.h>
#include <vtkCellSizeFilter.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkDataSet.h>
#include <vtkGenericCell.h>
#include <vtkIdList.h>
#include <vtkMeshQuality.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>

namespace tsfsl::test {

inline Vec3 pointOf(vtkPoints* pts, vtkIdType id) {
    double p[3];
    pts->GetPoint(id, p);
    return {p[0], p[1], p[2]};
}

// Signed volume enclosed by the loops (fan about each loop's vertex mean).
inline double loopsVolume(vtkPoints* pts, const std::vector<std::vector<vtkIdType>>& loops) {
    double v = 0;
    for (const auto& loop : loops) {
        Vec3 m{0, 0, 0};
        for (vtkIdType id : loop)
            m = m + pointOf(pts, id);
        m = m * (1.0 / static_cast<double>(loop.size()));
        for (std::size_t i = 0; i < loop.size(); ++i) {
            const Vec3 a = pointOf(pts, loop[i]), b = pointOf(pts, loop[(i + 1) % loop.size()]);
            v += dot(m, cross(a, b)) / 6.0;
        }
    }
    return v;
}

struct VtkVolumes {
    std::vector<double> quality, size, faces;
};

inline VtkVolumes vtkCellVolumes(vtkUnstructuredGrid* grid) {
    VtkVolumes out;
    const vtkIdType n = grid->GetNumberOfCells();
    vtkNew<vtkMeshQuality> q;
    q->SetInputData(grid);
    q->SetTetQualityMeasureToVolume();
    q->SetHexQualityMeasureToVolume();
    q->Update();
    vtkDataArray* quality = q->GetOutput()->GetCellData()->GetArray("Quality");
    vtkNew<vtkCellSizeFilter> sizes;
    sizes->SetInputData(grid);
    sizes->ComputeVertexCountOff();
    sizes->ComputeLengthOff();
    sizes->ComputeAreaOff();
    sizes->ComputeVolumeOn();
    sizes->Update();
    vtkDataArray* volume =
        vtkDataSet::SafeDownCast(sizes->GetOutput())->GetCellData()->GetArray("Volume");
    vtkNew<vtkGenericCell> cell;
    for (vtkIdType c = 0; c < n; ++c) {
        const int type = grid->GetCellType(c);
        out.quality.push_back(
            quality && (type == VTK_TETRA || type == VTK_HEXAHEDRON) ? quality->GetTuple1(c) : 0.0);
        out.size.push_back(volume ? volume->GetTuple1(c) : 0.0);
        grid->GetCell(c, cell);
        std::vector<std::vector<vtkIdType>> loops;
        for (int f = 0; f < cell->GetNumberOfFaces(); ++f) {
            vtkCell* face = cell->GetFace(f);
            std::vector<vtkIdType> loop;
            // GetFace gives the face's own points; their ids in the grid are its point ids
            for (vtkIdType i = 0; i < face->GetNumberOfPoints(); ++i)
                loop.push_back(face->GetPointId(i));
            loops.push_back(loop);
        }
        out.faces.push_back(loopsVolume(grid->GetPoints(), loops));
    }
    return out;
}

} // namespace tsfsl::test
