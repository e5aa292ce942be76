// vtk-volume-render INPUT.vtu --view OUT.json [--png IMAGE.png] [--frames N] [--threads N] ...
//
// The rendering peer of tsfsl-render (docs/benchmarks.md, "Rendering"): VTK 9.1's CPU ray caster
// for unstructured grids, vtkUnstructuredGridVolumeRayCastMapper (Bunyk cell-to-cell traversal
// over tetrahedra), set up to render what tsfsl-render rendered. It reads the camera, transfer
// function, background and field from the JSON that tsfsl-render writes beside its image, so the
// two render the same view of the same field with the same transfer function at the same size.
//
// INPUT: a .vtu (tsfsl-convert's, foamToVTK's internal.vtu), a legacy .vtk, or an OpenFOAM case
// directory / .foam file (vtkOpenFOAMReader, DecomposePolyhedra on, latest time).
// Pipeline: vtkXMLUnstructuredGridReader (only the one field) -> [vtkCellDataToPointData when a
// point field NAME or NAME_point is asked for and the file has only the cell field NAME] ->
// vtkDataSetTriangleFilter (tetrahedra only: the mapper needs them) -> the mapper in an offscreen
// vtkRenderWindow (it needs an X display: run under `xvfb-run -a`; this VTK has neither OSMesa nor
// EGL).
//
// Transfer function. tsfsl-render: emission c(s) and extinction sigma(s) = density * opacity(s)
// per unit world length. All of VTK's unstructured-grid ray integrators (homogeneous, linear,
// partial pre-integration, pre-integration) read the scalar opacity curve as an attenuation
// coefficient: tau(s) = opacity(s) / ScalarOpacityUnitDistance, alpha = 1 - exp(-tau l). So the
// exact mapping ("--opacity-map attenuation", the default) stores sigma(s) * u in the opacity
// curve with unit distance u, whatever u is (default 1). "--opacity-map alpha" instead stores
// 1 - exp(-sigma(s) u) (the alpha-per-unit-distance convention of VTK's image-data mappers),
// which agrees only to first order in sigma u.
//
// (Checked on a slab: a constant colour and sigma through a thickness L gives 1 - exp(-sigma L)
// within 8-bit rounding with every integrator.)
//
// Threads: the mapper casts rays on its own vtkMultiThreader threads; NumberOfThreads is set to
// --threads (default: all cores, at most VTK_MAX_THREADS = 64). vtkDataSetTriangleFilter is
// serial. (vtkSMPTools, the TBB back end, is not used: its 9.1 header does not compile as C++20.)
//
// What differs from tsfsl-render, by VTK's design: rays stop at accumulated alpha 0.99; the image
// is 8-bit RGBA, premultiplied, composited over the background by OpenGL; ray (x, y) goes through
// view coordinate x / (W - 1) * 2 - 1, i.e. the outer rays lie on the image edges (tsfsl-render
// casts through pixel centres), so the two images are offset by up to half a pixel towards the
// edges; the homogeneous integrator looks the transfer function up in a 1024-entry table over
// the data range (nearest entry). Tetrahedralising non-convex polyhedra with non-planar faces
// cell by cell gives tetrahedra that do not match across cells (VTK warns "Degenerate topology -
// cell face used more than twice"); rays that hit such a crack leave the mesh early, which shows
// as speckle and makes the peer faster, not slower. OpenFOAM case input (DecomposePolyhedra) has
// such cracks too, fewer.
//
// Prints one JSON line on stdout (times in seconds, peak RSS in KiB) and a human line on stderr.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/core.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <sys/resource.h>
#include <thread>
#include <unistd.h>
#include <vector>
#include <vtkCamera.h>
#include <vtkCellData.h>
#include <vtkCellDataToPointData.h>
#include <vtkColorTransferFunction.h>
#include <vtkDataArray.h>
#include <vtkDataSetTriangleFilter.h>
#include <vtkDoubleArray.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkMultiThreader.h>
#include <vtkNew.h>
#include <vtkOpenFOAMReader.h>
#include <vtkPNGWriter.h>
#include <vtkPiecewiseFunction.h>
#include <vtkPointData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkThreads.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridBunykRayCastFunction.h>
#include <vtkUnstructuredGridHomogeneousRayIntegrator.h>
#include <vtkUnstructuredGridLinearRayIntegrator.h>
#include <vtkUnstructuredGridPreIntegration.h>
#include <vtkUnstructuredGridReader.h>
#include <vtkUnstructuredGridVolumeRayCastMapper.h>
#include <vtkVolume.h>
#include <vtkVolumeProperty.h>
#include <vtkWindowToImageFilter.h>
#include <vtkXMLUnstructuredGridReader.h>

namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::json;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

long peakRssKiB() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss; // KiB on Linux
}

long currentRssKiB() {
    std::ifstream statm("/proc/self/statm");
    long pages = 0, resident = 0;
    statm >> pages >> resident;
    return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::array<double, 3> vec3(const json& j, const char* key) {
    const json& v = j.at(key);
    if (!v.is_array() || v.size() != 3)
        throw std::runtime_error(fmt::format("{}: not [x, y, z]", key));
    return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

struct View {
    bool perspective = false;
    std::array<double, 3> eye{}, target{}, up{};
    int width = 0, height = 0;
    double parallelScale = 0, viewAngle = 30;
    // [x, r, g, b] and [x, a], x in [0, 1] over the window
    std::vector<std::array<double, 4>> colors;
    std::vector<std::array<double, 2>> opacity;
    double lo = 0, hi = 1, density = 1;
    std::array<double, 3> background{0, 0, 0};
    std::string field, centring;
};

View readView(const std::filesystem::path& file) {
    std::ifstream in(file);
    if (!in) throw std::runtime_error(fmt::format("{}: cannot open", file.string()));
    json j;
    try {
        j = json::parse(in);
        View v;
        const json& cam = j.at("camera");
        const std::string projection = cam.at("projection").get<std::string>();
        if (projection != "orthographic" && projection != "perspective")
            throw std::runtime_error("camera.projection: " + projection);
        v.perspective = projection == "perspective";
        v.eye = vec3(cam, "eye");
        v.target = vec3(cam, "target");
        v.up = vec3(cam, "up");
        v.width = cam.at("width").get<int>();
        v.height = cam.at("height").get<int>();
        if (v.perspective)
            v.viewAngle = cam.at("view_angle").get<double>();
        else
            v.parallelScale = cam.at("parallel_scale").get<double>();
        const json& tf = j.at("transfer_function");
        for (const json& p : tf.at("colormap"))
            v.colors.push_back({p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>(),
                                p.at(3).get<double>()});
        for (const json& p : tf.at("opacity"))
            v.opacity.push_back({p.at(0).get<double>(), p.at(1).get<double>()});
        v.lo = tf.at("window").at(0).get<double>();
        v.hi = tf.at("window").at(1).get<double>();
        v.density = tf.at("density").get<double>();
        if (j.contains("background")) v.background = vec3(j, "background");
        if (j.contains("field")) {
            v.field = j["field"].value("name", "");
            v.centring = j["field"].value("centring", "");
        }
        if (v.width < 1 || v.height < 1 || v.colors.size() < 2 || v.opacity.size() < 2 ||
            !(v.lo < v.hi))
            throw std::runtime_error("bad size, window or fewer than 2 transfer points");
        return v;
    } catch (const json::exception& e) {
        throw std::runtime_error(fmt::format("{}: {}", file.string(), e.what()));
    } catch (const std::runtime_error& e) {
        throw std::runtime_error(fmt::format("{}: {}", file.string(), e.what()));
    }
}

// An OpenFOAM case through vtkOpenFOAMReader with DecomposePolyhedra on (its conforming split of
// each polyhedron into pyramids and tetrahedra about the cell centre): the internal mesh at the
// latest time (0 included), only the one cell field.
vtkSmartPointer<vtkUnstructuredGrid> readFoam(const std::filesystem::path& input,
                                              const std::string& cellField) {
    std::filesystem::path foam = input;
    if (std::filesystem::is_directory(input)) {
        const std::filesystem::path dir = std::filesystem::absolute(input).lexically_normal();
        const std::string name =
            (dir.has_filename() ? dir.filename() : dir.parent_path().filename()).string();
        foam = dir / (name + ".foam");
        if (!std::filesystem::exists(foam)) std::ofstream{foam};
    }
    vtkNew<vtkOpenFOAMReader> reader;
    reader->SetFileName(foam.c_str());
    reader->SetDecomposePolyhedra(1);
    reader->SetCreateCellToPoint(0);
    reader->SetReadZones(0);
    reader->SkipZeroTimeOff();
    reader->UpdateInformation();
    reader->DisableAllPatchArrays();
    reader->SetPatchArrayStatus("internalMesh", 1);
    reader->DisableAllCellArrays();
    reader->SetCellArrayStatus(cellField.c_str(), 1);
    reader->DisableAllPointArrays();
    reader->DisableAllLagrangianArrays();
    vtkDoubleArray* times = reader->GetTimeValues();
    if (times && times->GetNumberOfTuples() > 0)
        reader->UpdateTimeStep(times->GetValue(times->GetNumberOfTuples() - 1));
    else
        reader->Update();
    vtkMultiBlockDataSet* blocks = reader->GetOutput();
    for (unsigned b = 0; blocks && b < blocks->GetNumberOfBlocks(); ++b)
        if (auto* grid = vtkUnstructuredGrid::SafeDownCast(blocks->GetBlock(b))) {
            vtkSmartPointer<vtkUnstructuredGrid> out = vtkSmartPointer<vtkUnstructuredGrid>::New();
            out->ShallowCopy(grid);
            return out;
        }
    throw std::runtime_error(foam.string() + ": vtkOpenFOAMReader gave no internal mesh");
}

std::string arrayNames(vtkUnstructuredGrid* g) {
    std::string s;
    for (int i = 0; i < g->GetCellData()->GetNumberOfArrays(); ++i)
        s += fmt::format("{}{} (cell)", s.empty() ? "" : ", ", g->GetCellData()->GetArrayName(i));
    for (int i = 0; i < g->GetPointData()->GetNumberOfArrays(); ++i)
        s += fmt::format("{}{} (point)", s.empty() ? "" : ", ", g->GetPointData()->GetArrayName(i));
    return s.empty() ? "none" : s;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"VTK's unstructured-grid CPU ray caster, set up like a tsfsl-render run (the "
                 "rendering benchmark's peer). Needs an X display: run under xvfb-run -a."};
    std::string input, viewFile, png, field, centring, integrator = "auto",
                                                       opacityMap = "attenuation";
    int frames = 5, threads = 0, width = 0, height = 0;
    double unitDistance = 1;
    bool quiet = false;
    app.add_option("INPUT", input, ".vtu (or legacy .vtk) unstructured grid")->required();
    app.add_option("--view", viewFile,
                   "the JSON tsfsl-render wrote beside its image (camera, transfer_function, "
                   "background, field)")
        ->required();
    app.add_option("--png", png, "write the last frame here");
    app.add_option("--frames", frames, "frames to render (the first is reported apart)")
        ->check(CLI::PositiveNumber);
    app.add_option("--threads", threads, "ray-casting threads (default: all cores)")
        ->check(CLI::Range(1, VTK_MAX_THREADS));
    app.add_option("--field", field, "array to render (default: the view's field.name)");
    app.add_option("--centring", centring, "cell | point (default: the view's field.centring)")
        ->check(CLI::IsMember({"cell", "point"}));
    app.add_option("--width", width, "override the view's width")->check(CLI::PositiveNumber);
    app.add_option("--height", height, "override the view's height")->check(CLI::PositiveNumber);
    app.add_option("--integrator", integrator,
                   "auto (VTK's choice: homogeneous for cell data, pre-integration for point "
                   "data) | homogeneous | linear | preintegration (VTK 9.1's partial "
                   "pre-integration is left out: it crashes from the second frame on)")
        ->check(CLI::IsMember({"auto", "homogeneous", "linear", "preintegration"}));
    app.add_option("--opacity-map", opacityMap,
                   "attenuation: opacity curve = sigma u (exact for these integrators) | alpha: "
                   "1 - exp(-sigma u)")
        ->check(CLI::IsMember({"attenuation", "alpha"}));
    app.add_option("--unit-distance", unitDistance, "ScalarOpacityUnitDistance u")
        ->check(CLI::PositiveNumber);
    app.add_flag("-q,--quiet", quiet, "no human summary on stderr");
    CLI11_PARSE(app, argc, argv);

    try {
        View view = readView(viewFile);
        if (width) view.width = width;
        if (height) view.height = height;
        if (field.empty()) field = view.field;
        if (centring.empty()) centring = view.centring.empty() ? "cell" : view.centring;
        if (field.empty()) throw std::runtime_error("no field: give --field or field.name");
        if (!std::getenv("DISPLAY"))
            throw std::runtime_error("no X display (DISPLAY unset): run under xvfb-run -a");
        if (threads == 0)
            threads = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1,
                                 VTK_MAX_THREADS);

        // Read only the field wanted (and, for a point field, its cell-centred source).
        const std::string cellSource = centring == "point" && field.ends_with("_point")
                                           ? field.substr(0, field.size() - 6)
                                           : field;
        auto t0 = Clock::now();
        vtkSmartPointer<vtkUnstructuredGrid> grid;
        const std::filesystem::path inPath(input);
        if (std::filesystem::is_directory(inPath) || inPath.extension() == ".foam") {
            grid = readFoam(inPath, cellSource);
        } else if (inPath.extension() == ".vtk") {
            vtkNew<vtkUnstructuredGridReader> reader;
            reader->SetFileName(input.c_str());
            reader->Update();
            grid = reader->GetOutput();
        } else {
            vtkNew<vtkXMLUnstructuredGridReader> reader;
            reader->SetFileName(input.c_str());
            reader->UpdateInformation();
            for (int i = 0; i < reader->GetNumberOfCellArrays(); ++i) {
                const std::string name = reader->GetCellArrayName(i);
                reader->SetCellArrayStatus(name.c_str(), name == field || name == cellSource);
            }
            for (int i = 0; i < reader->GetNumberOfPointArrays(); ++i) {
                const std::string name = reader->GetPointArrayName(i);
                reader->SetPointArrayStatus(name.c_str(), name == field);
            }
            reader->Update();
            grid = reader->GetOutput();
        }
        if (!grid || grid->GetNumberOfCells() == 0)
            throw std::runtime_error(input + ": no cells read");
        const double readSeconds = secondsSince(t0);
        const long long cells = grid->GetNumberOfCells(), points = grid->GetNumberOfPoints();

        // The field, with its centring.
        double cellToPointSeconds = 0;
        vtkDataArray* scalars = nullptr;
        if (centring == "cell") {
            scalars = grid->GetCellData()->GetArray(field.c_str());
        } else if (!(scalars = grid->GetPointData()->GetArray(field.c_str()))) {
            if (!grid->GetCellData()->GetArray(cellSource.c_str()))
                throw std::runtime_error(fmt::format("{}: no point field {} nor cell field {} "
                                                     "(arrays: {})",
                                                     input, field, cellSource, arrayNames(grid)));
            t0 = Clock::now();
            vtkNew<vtkCellDataToPointData> c2p;
            c2p->SetInputData(grid);
            c2p->ProcessAllArraysOff();
            c2p->AddCellDataArray(cellSource.c_str());
            c2p->PassCellDataOff();
            c2p->Update();
            auto* out = vtkUnstructuredGrid::SafeDownCast(c2p->GetOutput());
            grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
            grid->ShallowCopy(out);
            grid->GetPointData()->GetArray(cellSource.c_str())->SetName(field.c_str());
            scalars = grid->GetPointData()->GetArray(field.c_str());
            cellToPointSeconds = secondsSince(t0);
        }
        if (!scalars)
            throw std::runtime_error(fmt::format("{}: no {} field {} (arrays: {})", input, centring,
                                                 field, arrayNames(grid)));
        if (scalars->GetNumberOfComponents() != 1)
            throw std::runtime_error(fmt::format("{}: field {} has {} components, need 1", input,
                                                 field, scalars->GetNumberOfComponents()));
        double range[2];
        scalars->GetRange(range);

        // Tetrahedralise (the mapper takes only tetrahedra). The polyhedral grid is dropped
        // afterwards, as a viewer holding only the tetrahedra would.
        t0 = Clock::now();
        vtkSmartPointer<vtkUnstructuredGrid> tets = vtkSmartPointer<vtkUnstructuredGrid>::New();
        {
            vtkNew<vtkDataSetTriangleFilter> tetra;
            tetra->SetInputData(grid);
            tetra->TetrahedraOnlyOn();
            tetra->Update();
            tets->ShallowCopy(tetra->GetOutput());
        }
        grid = nullptr;
        const double tetraSeconds = secondsSince(t0);
        const long long nTets = tets->GetNumberOfCells();
        if (nTets == 0)
            throw std::runtime_error(input + ": the triangle filter made no tetrahedra");

        // Transfer function: colour points at lo + x (hi - lo); opacity as documented above.
        vtkNew<vtkColorTransferFunction> color;
        color->SetColorSpaceToRGB();
        color->ClampingOn();
        for (const auto& p : view.colors)
            color->AddRGBPoint(view.lo + p[0] * (view.hi - view.lo), p[1], p[2], p[3]);
        vtkNew<vtkPiecewiseFunction> opacity;
        opacity->ClampingOn();
        for (const auto& p : view.opacity) {
            const double sigma = view.density * p[1];
            const double a = opacityMap == "attenuation" ? sigma * unitDistance
                                                         : 1 - std::exp(-sigma * unitDistance);
            opacity->AddPoint(view.lo + p[0] * (view.hi - view.lo), a);
        }
        vtkNew<vtkVolumeProperty> property;
        property->SetColor(color);
        property->SetScalarOpacity(opacity);
        property->SetScalarOpacityUnitDistance(unitDistance);
        property->SetInterpolationTypeToLinear();
        property->ShadeOff();
        property->IndependentComponentsOn();

        vtkNew<vtkUnstructuredGridVolumeRayCastMapper> mapper;
        mapper->SetInputData(tets);
        if (centring == "cell")
            mapper->SetScalarModeToUseCellFieldData();
        else
            mapper->SetScalarModeToUsePointFieldData();
        mapper->SelectScalarArray(field.c_str());
        // Full resolution every frame: no adaptive image sample distance.
        mapper->AutoAdjustSampleDistancesOff();
        mapper->SetImageSampleDistance(1.0f);
        mapper->SetMinimumImageSampleDistance(1.0f);
        mapper->SetNumberOfThreads(threads);
        if (integrator == "homogeneous")
            mapper->SetRayIntegrator(vtkNew<vtkUnstructuredGridHomogeneousRayIntegrator>());
        else if (integrator == "linear")
            mapper->SetRayIntegrator(vtkNew<vtkUnstructuredGridLinearRayIntegrator>());
        else if (integrator == "preintegration")
            mapper->SetRayIntegrator(vtkNew<vtkUnstructuredGridPreIntegration>());
        const std::string integratorUsed =
            integrator != "auto"
                ? integrator
                : (centring == "cell" ? "auto: homogeneous" : "auto: preintegration");

        vtkNew<vtkVolume> volume;
        volume->SetMapper(mapper);
        volume->SetProperty(property);

        vtkNew<vtkRenderer> renderer;
        renderer->SetBackground(view.background.data());
        renderer->AddVolume(volume);
        vtkNew<vtkRenderWindow> window;
        window->SetOffScreenRendering(1);
        window->SetMultiSamples(0);
        window->SetSize(view.width, view.height);
        window->AddRenderer(renderer);

        vtkCamera* camera = renderer->GetActiveCamera();
        camera->SetPosition(view.eye.data());
        camera->SetFocalPoint(view.target.data());
        camera->SetViewUp(view.up.data());
        camera->OrthogonalizeViewUp();
        if (view.perspective) {
            camera->ParallelProjectionOff();
            camera->SetViewAngle(view.viewAngle);
        } else {
            camera->ParallelProjectionOn();
            camera->SetParallelScale(view.parallelScale);
        }
        renderer->ResetCameraClippingRange();

        std::vector<double> frameSeconds;
        for (int i = 0; i < frames; ++i) {
            t0 = Clock::now();
            window->Render();
            frameSeconds.push_back(secondsSince(t0));
        }
        const double first = frameSeconds.front();
        const double rest =
            frames > 1 ? median({frameSeconds.begin() + 1, frameSeconds.end()}) : first;

        if (!png.empty()) {
            vtkNew<vtkWindowToImageFilter> grab;
            grab->SetInput(window);
            grab->SetInputBufferTypeToRGB();
            grab->ReadFrontBufferOff();
            grab->Update();
            vtkNew<vtkPNGWriter> writer;
            writer->SetFileName(png.c_str());
            writer->SetInputConnection(grab->GetOutputPort());
            writer->Write();
            if (writer->GetErrorCode() != 0) throw std::runtime_error(png + ": PNG write failed");
        }

        const double rays = static_cast<double>(view.width) * view.height;
        json out = {
            {"renderer", "vtkUnstructuredGridVolumeRayCastMapper"},
            {"input", input},
            {"field", {{"name", field}, {"centring", centring}, {"range", {range[0], range[1]}}}},
            {"cells", cells},
            {"points", points},
            {"tetrahedra", nTets},
            {"width", view.width},
            {"height", view.height},
            {"threads", mapper->GetNumberOfThreads()},
            {"integrator", integratorUsed},
            {"opacity_map", opacityMap},
            {"unit_distance", unitDistance},
            {"time",
             {{"read_s", readSeconds},
              {"cell_to_point_s", cellToPointSeconds},
              {"tetrahedralize_s", tetraSeconds},
              {"first_frame_s", first},
              {"frame_s", rest},
              {"frames_s", frameSeconds}}},
            {"rays_per_s", rest > 0 ? rays / rest : 0.0},
            {"peak_rss_kib", peakRssKiB()},
            {"rss_end_kib", currentRssKiB()},
        };
        if (!png.empty()) out["png"] = png;
        fmt::print("{}\n", out.dump());
        std::fflush(stdout);
        if (!quiet)
            fmt::print(stderr,
                       "vtk-volume-render: {} cells -> {} tets; read {:.3f} s, c2p {:.3f} s, "
                       "tetrahedralize {:.3f} s; {}x{}, {} threads, {}: first frame {:.3f} s, "
                       "frame {:.3f} s median of {} ({:.2f} M rays/s); peak RSS {:.0f} MiB\n",
                       cells, nTets, readSeconds, cellToPointSeconds, tetraSeconds, view.width,
                       view.height, mapper->GetNumberOfThreads(), integratorUsed, first, rest,
                       std::max(frames - 1, 1), rest > 0 ? rays / rest / 1e6 : 0.0,
                       peakRssKiB() / 1024.0);
    } catch (const std::exception& e) {
        fmt::print(stderr, "vtk-volume-render: {}\n", e.what());
        return 1;
    }
    return 0;
}
