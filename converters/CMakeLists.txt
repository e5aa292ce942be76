# converters: one reader or writer per mesh file format, each producing or consuming a
# tsfsl::PolyMesh (the .tsfsl file is written by tsfsl::builder, read back here through formats).
add_library(tsfsl_converters
  src/ImportError.cpp
  src/FileBuffer.cpp
  src/FoamTokenizer.cpp
  src/FoamLists.cpp
  src/OpenFoamReader.cpp
  src/OpenFoamDecomposedCase.cpp
  src/OpenFoamFields.cpp
  src/FoamDimensions.cpp
  src/OpenFoamWriter.cpp
  src/FluentScanner.cpp
  src/FluentSections.cpp
  src/FluentReader.cpp
  src/Extrude2D.cpp
  src/VtkMessages.cpp
  src/VtkCells.cpp
  src/CheckedLegacyReader.cpp
  src/VtkXmlSizes.cpp
  src/VtkReader.cpp
  src/VtuWriter.cpp
  src/MeshReader.cpp
  src/TsfslImporter.cpp
)
add_library(tsfsl::converters ALIAS tsfsl_converters)
target_include_directories(tsfsl_converters PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tsfsl_converters
  PUBLIC tsfsl::mesh
  PRIVATE tsfsl::formats ZLIB::ZLIB FastFloat::fast_float fmt::fmt TBB::tbb nlohmann_json::nlohmann_json tsfsl_warnings
          VTK::CommonCore VTK::CommonDataModel VTK::IOLegacy VTK::IOXML VTK::IOXMLParser VTK::IOCore)
vtk_module_autoinit(TARGETS tsfsl_converters
                    MODULES VTK::CommonCore VTK::CommonDataModel VTK::IOLegacy VTK::IOXML VTK::IOXMLParser VTK::IOCore)
