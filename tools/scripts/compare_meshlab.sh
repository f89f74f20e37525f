#!/usr/bin/env bash
# compare_meshlab.sh: our simplification against MeshLab's and OpenMesh's at the same vertex count.
#
# Usage: tools/scripts/compare_meshlab.sh [DATA_DIR] [TARGET]
#   DATA_DIR  folder searched (recursively) for *.obj *.stl *.off *.ply; default $QLOSS_SHARED/data/abc
#   TARGET    vertex count of every output; default 2500
# Needs g++ and Eigen, plus MeshLab (meshlabserver), Xvfb and, optionally, OpenMesh's apps:
#   apt-get install -y meshlab xvfb libopenmesh-apps
# Set SIMPLIFY_MESH to a built tools/scripts/simplify_mesh.cpp to skip compiling it here.
# Not run by the tests.
#
# Every mesh is simplified three ways to TARGET vertices, at its own scale (MeshLab's results
# depend on the scale): ours (resample_to_count), MeshLab's "Quadric Edge Collapse Decimation" with its
# default parameters (it targets faces: TargetFaceNum starts at 2 (TARGET - χ) - #boundary edges
# and is corrected until it leaves exactly TARGET vertices), and OpenMesh's decimater with its
# quadric and normal-flip modules (halfedge collapses: vertices stay at input positions). Each
# output is measured against the input the same way: MeshLab's "Hausdorff Distance" filter, run
# in both directions with vertex, edge and face samples; the larger maximum is the two-sided
# Hausdorff distance. The table reports it as a fraction of the bounding-box diagonal, as MeshLab
# prints it (6 decimals: 0 means below 5e-7); ratio is ours over the better MeshLab result.
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
data=${1:-${QLOSS_SHARED:?give DATA_DIR or set QLOSS_SHARED}/data/abc}
target=${2:-2500}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

driver=${SIMPLIFY_MESH:-}
if [[ -z $driver ]]; then
  driver=$work/simplify_mesh
  g++ -O2 -march=native -std=c++20 -fopenmp -DEIGEN_DONT_PARALLELIZE -I/usr/include/eigen3 \
    -I"$root" "$root"/geometry/*.cpp "$root"/core/rng.cpp "$root"/core/io/file_bytes.cpp "$root"/core/io/atomic_file.cpp \
    "$root/tools/scripts/simplify_mesh.cpp" \
    -o "$driver"
fi

# decimate.mlx: every parameter of the filter must be listed; these are MeshLab's defaults.
cat > "$work/decimate.mlx" <<'EOF'
<!DOCTYPE FilterScript>
<FilterScript>
 <filter name="Simplification: Quadric Edge Collapse Decimation">
  <Param type="RichInt" value="@FACES@" name="TargetFaceNum"/>
  <Param type="RichFloat" value="0" name="TargetPerc"/>
  <Param type="RichFloat" value="0.3" name="QualityThr"/>
  <Param type="RichBool" value="false" name="PreserveBoundary"/>
  <Param type="RichFloat" value="1" name="BoundaryWeight"/>
  <Param type="RichBool" value="@NORMAL@" name="PreserveNormal"/>
  <Param type="RichBool" value="false" name="PreserveTopology"/>
  <Param type="RichBool" value="true" name="OptimalPlacement"/>
  <Param type="RichBool" value="false" name="PlanarQuadric"/>
  <Param type="RichFloat" value="0.001" name="PlanarWeight"/>
  <Param type="RichBool" value="false" name="QualityWeight"/>
  <Param type="RichBool" value="true" name="AutoClean"/>
  <Param type="RichBool" value="false" name="Selected"/>
 </filter>
</FilterScript>
EOF

# hausdorff.mlx: layer 0 is the input, layer 1 the simplified mesh; both directions.
hausdorff_filter() {
  cat <<EOF
 <filter name="Hausdorff Distance">
  <Param type="RichMesh" value="$1" name="SampledMesh"/>
  <Param type="RichMesh" value="$2" name="TargetMesh"/>
  <Param type="RichBool" value="false" name="SaveSample"/>
  <Param type="RichBool" value="true" name="SampleVert"/>
  <Param type="RichBool" value="true" name="SampleEdge"/>
  <Param type="RichBool" value="false" name="SampleFauxEdge"/>
  <Param type="RichBool" value="true" name="SampleFace"/>
  <Param type="RichInt" value="500000" name="SampleNum"/>
  <Param type="RichAbsPerc" value="100000" min="0" max="100000" name="MaxDist"/>
 </filter>
EOF
}
{
  echo '<!DOCTYPE FilterScript>'
  echo '<FilterScript>'
  hausdorff_filter 0 1
  hausdorff_filter 1 0
  echo '</FilterScript>'
} > "$work/hausdorff.mlx"

meshlab() { xvfb-run -a meshlabserver "$@" > "$work/meshlab.out" 2>&1; }

# vertex_count FILE: the vertex count in a PLY or OFF header.
vertex_count() {
  case $1 in
    *.ply) grep -a -m1 '^element vertex' "$1" | awk '{print $3}' ;;
    *.off) awk 'NR == 1 && NF > 1 {print $2; exit} NR == 2 {print $1; exit}' "$1" ;;
  esac
}

# hausdorff INPUT OUTPUT: two-sided Hausdorff distance as a fraction of the bounding-box diagonal.
hausdorff() {
  [[ -s $2 ]] || { echo "-"; return; }
  rm -f "$work/hausdorff.log"  # meshlabserver appends to its log
  meshlab -i "$1" "$2" -s "$work/hausdorff.mlx" -l "$work/hausdorff.log"
  awk '/w.r.t. BBox Diag/ { getline; print $5 + 0 }' "$work/hausdorff.log" | sort -g | tail -1
}

# meshlab_decimate INPUT OUTPUT PRESERVE_NORMAL FACES: decimates until OUTPUT has TARGET vertices
# (at most 5 tries); prints the Hausdorff distance, with the vertex count if it is not TARGET.
meshlab_decimate() {
  local faces=$4 got=0
  for _ in 1 2 3 4 5; do
    sed "s/@FACES@/$faces/; s/@NORMAL@/$3/" "$work/decimate.mlx" > "$work/run.mlx"
    meshlab -i "$1" -o "$2" -s "$work/run.mlx"
    got=$(vertex_count "$2")
    ((got == target)) && break
    faces=$((faces + 2 * (target - got)))
  done
  local h
  h=$(hausdorff "$1" "$2")
  ((got == target)) && echo "$h" || echo "$h($got)"
}

printf '%-46s %6s %9s %9s %9s %9s %6s %7s\n' mesh verts ours meshlab ml_normal openmesh ratio ours_ms
find "$data" -type f \( -name '*.obj' -o -name '*.stl' -o -name '*.off' -o -name '*.ply' \) |
  sort | while read -r mesh; do
  name=$(basename "$mesh")
  name=${name%.*}
  prefix=$work/$name
  read -r nv nf euler boundary nout ms < <("$driver" "$mesh" "$target" "$prefix")
  ours=$(hausdorff "${prefix}_in.ply" "${prefix}_ours.ply")
  ml="-" mln="-" om="-" ratio="-"
  if ((nv > target)); then
    faces=$((2 * (target - euler) - boundary))
    ml=$(meshlab_decimate "${prefix}_in.ply" "${prefix}_meshlab.ply" false "$faces")
    mln=$(meshlab_decimate "${prefix}_in.ply" "${prefix}_meshlab_normal.ply" true "$faces")
    if command -v OpenMesh-commandlineDecimater > /dev/null; then
      OpenMesh-commandlineDecimater -M Q -M NF -n "-$target" -i "${prefix}_in.obj" \
        -o "${prefix}_openmesh.off" > /dev/null 2>&1 || true
      om=$(hausdorff "${prefix}_in.ply" "${prefix}_openmesh.off")
    fi
    ratio=$(awk -v a="$ours" -v b="${ml%%(*}" -v c="${mln%%(*}" \
      'BEGIN { m = b < c ? b : c; if (m > 0) printf "%.2f", a / m; else print "-" }')
  fi
  printf '%-46s %6s %9s %9s %9s %9s %6s %7s\n' "${name:0:46}" "$nv" "$ours" "$ml" "$mln" "$om" "$ratio" "$ms"
done
