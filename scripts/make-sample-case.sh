#!/usr/bin/env bash
# make-sample-case.sh KIND DIR [--binary] [--gz] [--size N]
#
# Generates an OpenFOAM case with OpenFOAM's own tools, for the demo and the conformance tests:
#   hex   blockMesh: a graded two-block box (hexahedra), three patches
#   poly  TetGen fills an L-shaped prism with tetrahedra, tetgenToFoam turns it into an OpenFOAM
#         mesh and polyDualMesh into its dual: general polyhedra with non-planar faces, a
#         non-convex domain (the recipe of the project's mesh corpus, at a small size)
#   tet   the tetgenToFoam tetrahedral mesh of the same L-shaped prism
# --binary  rewrite the mesh with foamFormatConvert in binary (faceCompactList)
# --gz      rewrite the mesh ASCII, every file gzip-compressed (writeCompression on)
# --size N  resolution: cells along the box edge (hex) or ~N^3 tetrahedra points (poly/tet)
# Afterwards DIR holds the case and DIR/log.checkMesh, the output of plain checkMesh (with
# writePrecision 17, so its volumes carry 17 significant digits) for comparisons.
set -euo pipefail
kind=${1:?usage: make-sample-case.sh hex|poly|tet DIR [--binary] [--gz] [--size N]}
dir=${2:?usage: make-sample-case.sh hex|poly|tet DIR [--binary] [--gz] [--size N]}
shift 2
format=ascii compression=off size=8
while [ $# -gt 0 ]; do
    case $1 in
        --binary) format=binary ;;
        --gz) compression=on ;;
        --size) size=$2; shift ;;
        *) echo "make-sample-case.sh: unknown option $1" >&2; exit 2 ;;
    esac
    shift
done
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
export LC_ALL=C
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
poly|tet)
    command -v tetgen >/dev/null && command -v tetgenToFoam >/dev/null && command -v polyDualMesh >/dev/null ||
        { echo "make-sample-case.sh: tetgen, tetgenToFoam and polyDualMesh are needed (scripts/setup.sh)" >&2; exit 2; }
    mkdir -p tetgen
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
    # maximum tet volume from the requested resolution: ~size^3 tets in the unit cube
    vol=$(awk -v n="$size" 'BEGIN { printf "%.3g", 1.0 / (n * n * n) }')
    ( cd tetgen && run tetgen tetgen -pq1.4a"$vol" lprism.poly )
    run tetgenToFoam tetgenToFoam tetgen/lprism.1
    rm -f tetgen/lprism.1.*
    if [ "$kind" = poly ]; then run polyDualMesh polyDualMesh 60 -overwrite; rm -f ./*.obj; fi
    ;;
*) echo "make-sample-case.sh: unknown kind '$kind' (hex, poly or tet)" >&2; exit 2 ;;
esac
rm -rf constant/polyMesh/sets

if [ "$format" = binary ] || [ "$compression" = on ]; then
    sed -i -e "s/^writeFormat .*/writeFormat     $format;/" \
           -e "s/^writeCompression .*/writeCompression $compression;/" system/controlDict
    run foamFormatConvert foamFormatConvert -constant
    sed -i -e "s/^writeFormat .*/writeFormat     ascii;/" -e "s/^writeCompression .*/writeCompression off;/" system/controlDict
fi
run checkMesh checkMesh
rm -rf constant/polyMesh/sets
