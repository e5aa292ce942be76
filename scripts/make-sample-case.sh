#!/usr/bin/env bash
# make-sample-case.sh KIND DIR [--binary] [--gz] [--size N] [--export]
#
# Generates an OpenFOAM case with OpenFOAM's own tools, for the demo and the conformance tests:
#   hex      blockMesh: a graded two-block box (hexahedra), three patches
#   poly     TetGen fills an L-shaped prism with tetrahedra, tetgenToFoam turns it into an OpenFOAM
#            mesh and polyDualMesh into its dual: general polyhedra with non-planar faces, a
#            non-convex domain (the recipe of the project's mesh corpus, at a small size); checkMesh
#            finds incorrectly oriented face pyramids in its concave dual cells ("Failed 1 mesh
#            checks"), as it does for the corpus meshes
#   tet      the tetgenToFoam tetrahedral mesh of the same L-shaped prism
#   polybox  the same recipe on a convex box [0,2]x[0,1]x[0,1]: general polyhedra, "Mesh OK."
#   refined  blockMesh box [0,2]x[0,1]x[0,1] (2N x N x N graded hexahedra), then refineMesh splits
#            each cell inside a topoSet box into 2x2x2: their neighbours stay whole but get split
#            faces or edges, which makes them polyhedra (split-hex cells, as snappyHexMesh makes)
#   skewed   blockMesh: one hexahedral block sheared far over its base, its top face warped and
#            graded: severely non-orthogonal faces and boundary faces with skewness > 4, so
#            checkMesh fails it for skewness ("Failed 1 mesh checks")
#   twoblocks blockMesh: two boxes that do not touch, two regions (checkMesh: "Number of regions:
#            2", a warning; "Mesh OK.")
#   thin     blockMesh: a slab of N x N unit cells, 0.0005 thick: aspect ratio 2000 > 1000
#            (checkMesh: "High aspect ratio cells", "Failed 1 mesh checks")
#   elbow    the OpenFOAM tutorial's 2D Fluent mesh (openfoam-examples, icoFoam/elbow, or
#            $TSFSL_ELBOW_MSH), unpacked to DIR/elbow.msh and converted by fluentMeshToFoam
#            (which extrudes it one cell thick); points written with 17 digits
# --binary  rewrite the mesh with foamFormatConvert in binary (faceCompactList)
# --gz      rewrite the mesh ASCII, every file gzip-compressed (writeCompression on)
# --size N  resolution: cells along the box edge (hex, refined) or ~N^3 tetrahedra points
#           (poly, tet, polybox); cells per block edge (skewed, twoblocks, thin); ignored for
#           elbow
# --export  afterwards export the mesh with foamToVTK and foamMeshToFluent
#           (scripts/export-sample-case.sh)
# Afterwards DIR holds the case and DIR/log.checkMesh, the output of plain checkMesh (with
# writePrecision 17, so its figures carry 17 significant digits) for comparisons, and
# DIR/log.checkMesh-allGeometry, that of checkMesh -allGeometry.
set -euo pipefail
usage="usage: make-sample-case.sh hex|poly|tet|polybox|refined|skewed|twoblocks|thin|elbow DIR [--binary] [--gz] [--size N] [--export]"
kind=${1:?$usage}
dir=${2:?$usage}
shift 2
format=ascii compression=off size=8 export=no
while [ $# -gt 0 ]; do
    case $1 in
        --binary) format=binary ;;
        --gz) compression=on ;;
        --size) size=${2:?$usage}; shift ;;
        --export) export=yes ;;
        *) echo "make-sample-case.sh: unknown option $1" >&2; exit 2 ;;
    esac
    shift
done
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
export LC_ALL=C
scripts=$(cd "$(dirname "$0")" && pwd)
for t in blockMesh checkMesh foamFormatConvert; do
    command -v $t >/dev/null || { echo "make-sample-case.sh: OpenFOAM's $t not found (scripts/setup.sh installs openfoam)" >&2; exit 2; }
done

run() { # run LOG CMD...: quiet on success, the log on failure
    local lg=$1; shift
    if ! "$@" > "log.$lg" 2>&1; then echo "make-sample-case.sh: '$*' failed in $PWD:" >&2; tail -20 "log.$lg" >&2; exit 1; fi
}

header() { # header CLASS OBJECT [LOCATION]
    cat <<HDR
FoamFile
{
    version     2.0;
    format      ascii;
    class       $1;
    ${3:+location    "$3";}
    object      $2;
}
HDR
}

rm -rf "$dir"; mkdir -p "$dir/system" "$dir/constant"; cd "$dir"
{ header dictionary controlDict system; cat <<DICT
application     none;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         1;
deltaT          1;
writeControl    timeStep;
writeInterval   1;
writeFormat     ascii;
writePrecision  17;
writeCompression off;
timeFormat      general;
timePrecision   6;
DICT
} > system/controlDict
{ header dictionary fvSchemes system; cat <<'DICT'
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes { default none; }
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
DICT
} > system/fvSchemes
{ header dictionary fvSolution system; echo 'solvers {}'; } > system/fvSolution

case $kind in
hex)
    n=$size
    { header dictionary blockMeshDict system; cat <<DICT
scale 1;
vertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 0.5) (1 0 0.5) (1 1 0.5) (0 1 0.5)
           (2 0 0) (2 1 0) (2 0 0.5) (2 1 0.5) );
blocks ( hex (0 1 2 3 4 5 6 7) ($n $n $(( (n + 1) / 2 ))) simpleGrading (2 1 0.5)
         hex (1 8 9 2 5 10 11 6) ($n $n $(( (n + 1) / 2 ))) simpleGrading (0.5 1 0.5) );
boundary
(
    inlet  { type patch; faces ( (0 4 7 3) ); }
    outlet { type patch; faces ( (8 9 11 10) ); }
    walls  { type wall;  faces ( (0 1 5 4) (1 8 10 5) (3 7 6 2) (2 6 11 9)
                                 (0 3 2 1) (1 2 9 8) (4 5 6 7) (5 10 11 6) ); }
);
DICT
    } > system/blockMeshDict
    run blockMesh blockMesh
    ;;
skewed|twoblocks|thin)
    n=$size
    case $kind in
    skewed) geometry="vertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (4 0 1) (5 0 1) (5.3 1.4 1) (4 1 1) );
blocks ( hex (0 1 2 3 4 5 6 7) ($n $n $n) simpleGrading (1 1 3) );
defaultPatch { name sides; type wall; }
boundary ( bottom { type wall; faces ( (0 3 2 1) ); } top { type patch; faces ( (4 5 6 7) ); } );" ;;
    twoblocks) geometry="vertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1)
           (2 0 0) (3 0 0) (3 1 0) (2 1 0) (2 0 1) (3 0 1) (3 1 1) (2 1 1) );
blocks ( hex (0 1 2 3 4 5 6 7) ($n $n $n) simpleGrading (1 1 1)
         hex (8 9 10 11 12 13 14 15) ($n $n $(( (n + 1) / 2 ))) simpleGrading (2 1 1) );
defaultPatch { name walls; type wall; }
boundary ( );" ;;
    thin) # unit cells 0.0005 thick: aspect ratio 2 / 0.001 = 2000 (n x n cells, 1 thick)
        geometry="vertices ( (0 0 0) ($n 0 0) ($n $n 0) (0 $n 0) (0 0 0.0005) ($n 0 0.0005) ($n $n 0.0005) (0 $n 0.0005) );
blocks ( hex (0 1 2 3 4 5 6 7) ($n $n 1) simpleGrading (1 1 1) );
defaultPatch { name walls; type wall; }
boundary ( );" ;;
    esac
    { header dictionary blockMeshDict system; echo "scale 1;"; echo "$geometry"; } > system/blockMeshDict
    run blockMesh blockMesh
    ;;
poly|tet|polybox)
    command -v tetgen >/dev/null && command -v tetgenToFoam >/dev/null && command -v polyDualMesh >/dev/null ||
        { echo "make-sample-case.sh: tetgen, tetgenToFoam and polyDualMesh are needed (scripts/setup.sh)" >&2; exit 2; }
    mkdir -p tetgen
    if [ "$kind" = polybox ]; then
        geom=box
        # box [0,2]x[0,1]x[0,1]; facet markers 1 (bottom), 2 (top), 3 (sides)
        cat > tetgen/box.poly <<'POLY'
8 3 0 0
1 0 0 0
2 2 0 0
3 2 1 0
4 0 1 0
5 0 0 1
6 2 0 1
7 2 1 1
8 0 1 1
6 1
1 0 1
4 1 4 3 2
1 0 2
4 5 6 7 8
1 0 3
4 1 2 6 5
1 0 3
4 2 3 7 6
1 0 3
4 3 4 8 7
1 0 3
4 4 1 5 8
0
0
POLY
    else
        geom=lprism
        # L-shaped prism: polygon (0,0)(2,0)(2,1)(1,1)(1,2)(0,2), z in [0,1]; facet markers 1..3
        cat > tetgen/lprism.poly <<'POLY'
12 3 0 0
1 0 0 0
2 2 0 0
3 2 1 0
4 1 1 0
5 1 2 0
6 0 2 0
7 0 0 1
8 2 0 1
9 2 1 1
10 1 1 1
11 1 2 1
12 0 2 1
8 1
1 0 1
6 1 6 5 4 3 2
1 0 2
6 7 8 9 10 11 12
1 0 3
4 1 2 8 7
1 0 3
4 2 3 9 8
1 0 3
4 3 4 10 9
1 0 3
4 4 5 11 10
1 0 3
4 5 6 12 11
1 0 3
4 6 1 7 12
0
0
POLY
    fi
    # maximum tet volume from the requested resolution: ~size^3 tets in the unit cube
    vol=$(awk -v n="$size" 'BEGIN { printf "%.3g", 1.0 / (n * n * n) }')
    ( cd tetgen && run tetgen tetgen -pq1.4a"$vol" $geom.poly )
    run tetgenToFoam tetgenToFoam tetgen/$geom.1
    rm -f tetgen/$geom.1.*
    if [ "$kind" != tet ]; then run polyDualMesh polyDualMesh 60 -overwrite; rm -f ./*.obj; fi
    ;;
refined)
    command -v topoSet >/dev/null && command -v refineMesh >/dev/null ||
        { echo "make-sample-case.sh: OpenFOAM's topoSet and refineMesh are needed (scripts/setup.sh)" >&2; exit 2; }
    n=$size
    { header dictionary blockMeshDict system; cat <<DICT
scale 1;
vertices ( (0 0 0) (2 0 0) (2 1 0) (0 1 0) (0 0 1) (2 0 1) (2 1 1) (0 1 1) );
blocks ( hex (0 1 2 3 4 5 6 7) ($(( 2 * n )) $n $n) simpleGrading (1.5 1 0.7) );
boundary
(
    inlet  { type patch; faces ( (0 4 7 3) ); }
    outlet { type patch; faces ( (1 2 6 5) ); }
    walls  { type wall;  faces ( (0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7) ); }
);
DICT
    } > system/blockMeshDict
    # the refined box reaches the top wall, so split faces occur on the boundary too
    { header dictionary topoSetDict system; cat <<'DICT'
actions
(
    { name refine; type cellSet; action new; source boxToCell; box (0.5 0.25 0.25) (1.25 0.75 2); }
);
DICT
    } > system/topoSetDict
    { header dictionary refineMeshDict system; cat <<'DICT'
set refine;
coordinateSystem global;
globalCoeffs { tan1 (1 0 0); tan2 (0 1 0); }
directions ( tan1 tan2 normal );
useHexTopology true;
geometricCut false;
writeMesh false;
DICT
    } > system/refineMeshDict
    run blockMesh blockMesh
    run topoSet topoSet
    run refineMesh refineMesh -overwrite -dict system/refineMeshDict
    rm -rf 0 # refineMesh -overwrite leaves 0/polyMesh/cellMap; OpenFOAM would look there first
    ;;
elbow)
    command -v fluentMeshToFoam >/dev/null ||
        { echo "make-sample-case.sh: OpenFOAM's fluentMeshToFoam is needed (scripts/setup.sh)" >&2; exit 2; }
    msh=${TSFSL_ELBOW_MSH:-/usr/share/doc/openfoam-examples/examples/incompressible/icoFoam/elbow/elbow.msh.gz}
    [ -f "$msh" ] || { echo "make-sample-case.sh: $msh not found (scripts/setup.sh installs openfoam-examples)" >&2; exit 2; }
    gzip -dc "$msh" > elbow.msh
    run fluentMeshToFoam fluentMeshToFoam elbow.msh
    ;;
*) echo "make-sample-case.sh: unknown kind '$kind' (hex, poly, tet, polybox, refined, skewed, twoblocks, thin or elbow)" >&2; exit 2 ;;
esac
rm -rf constant/polyMesh/sets

if [ "$format" = binary ] || [ "$compression" = on ]; then
    sed -i -e "s/^writeFormat .*/writeFormat     $format;/" \
           -e "s/^writeCompression .*/writeCompression $compression;/" system/controlDict
    run foamFormatConvert foamFormatConvert -constant
    sed -i -e "s/^writeFormat .*/writeFormat     ascii;/" -e "s/^writeCompression .*/writeCompression off;/" system/controlDict
fi
run checkMesh checkMesh
run checkMesh-allGeometry checkMesh -allGeometry
# what checkMesh leaves for failed checks and several regions: face, cell and point sets, and the
# cell-to-region map
rm -rf constant/polyMesh/sets constant/cellToRegion
if [ "$export" = yes ]; then "$scripts/export-sample-case.sh" .; fi
