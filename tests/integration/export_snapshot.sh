#!/usr/bin/env bash
# Snapshots and their export, through the real executable and real readers:
# `run --snapshot-strain` keeps frames in output.h5, `export-snapshot` writes
# a LAMMPS dump read back by ASE (Debian's python3-ase) and XDMF files read
# back by meshio (python3-meshio); positions, orientations and the box equal
# the datasets of output.h5 (read with h5py). Bad input names the value.
# Usage: export_snapshot.sh path/to/rodflow   (exit 77: the readers are missing)
set -uo pipefail
RODFLOW="$1"
PY=/usr/bin/python3  # Debian's: the modules are installed for it
if ! "$PY" -c 'import ase.io, meshio, h5py, numpy' 2>/dev/null; then
  echo "SKIP: $PY lacks ase, meshio or h5py (scripts/setup.sh installs them)"
  exit 77
fi
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
fails=0
check() {  # check NAME CONDITION...
  local name="$1"; shift
  if "$@"; then echo "ok: $name"; else echo "FAIL: $name"; fails=$((fails + 1)); fi
}

SMALL=(--q 2 --inertial 0.1 --particles 150 --strain-equilibrate 0.1 --strain-average 0.2
       --sample-strain 0.02 --quiet)
"$RODFLOW" run "${SMALL[@]}" --snapshot-strain 0.1 --out "$TMP/output.h5" > /dev/null
check "run with snapshots exits 0" test $? -eq 0
"$RODFLOW" run "${SMALL[@]}" --out "$TMP/plain.h5" > /dev/null
check "run without snapshots exits 0" test $? -eq 0

"$RODFLOW" export-snapshot --input "$TMP/output.h5" --format lammps --all --out "$TMP/all.dump"
check "export lammps --all exits 0" test $? -eq 0
"$RODFLOW" export-snapshot --input "$TMP/output.h5" --format xdmf --all --out "$TMP/all.xdmf"
check "export xdmf --all exits 0" test $? -eq 0
"$RODFLOW" export-snapshot --input "$TMP/output.h5" --format xdmf --frame 1 --out "$TMP/f1.xdmf"
check "export xdmf --frame 1 exits 0" test $? -eq 0
"$RODFLOW" export-snapshot --input "$TMP/output.h5" --format lammps --out "$TMP/last.dump"
check "export lammps (last frame) exits 0" test $? -eq 0
check "dump has the OVITO columns" grep -q \
  '^ITEM: ATOMS id type x y z quatw quati quatj quatk shapex shapey shapez radius length$' \
  "$TMP/all.dump"
check "dump has a triclinic box" grep -q '^ITEM: BOX BOUNDS xy xz yz pp pp pp$' "$TMP/all.dump"

"$PY" - "$TMP/output.h5" "$TMP/all.dump" "$TMP/all.xdmf" "$TMP/f1.xdmf" "$TMP/last.dump" <<'PYEOF'
import sys
import numpy as np, h5py, ase.io, meshio

h5, dump, xall, x1, last = sys.argv[1:6]
with h5py.File(h5, "r") as f:
    s = f["snapshots"]
    pos, quat, axes = s["positions"][()], s["orientations"][()], s["axes"][()]
    box, strain = s["box"][()], s["strain"][()]
    radius, length, half = s["radius"][()], s["length"][()], s["half_length"][()]
    units = s["positions"].attrs["units"]
F, N, _ = pos.shape
assert F == 4, F                      # strain 0, 0.1, 0.2 and 0.3 of 0.3
assert np.allclose(strain, [0, 0.1, 0.2, 0.3], atol=0.01), strain
assert np.array_equal(length, 2 * half)
assert "d" in str(units)

def dump_columns(path):
    """The ATOMS columns of every block, by header name (numpy on the text)."""
    blocks, lines, i = [], open(path).read().splitlines(), 0
    while i < len(lines):
        assert lines[i] == "ITEM: TIMESTEP"
        n = int(lines[i + 3])
        names = lines[i + 8].split()[2:]
        rows = np.array([[float(v) for v in l.split()] for l in lines[i + 9:i + 9 + n]])
        blocks.append({k: rows[:, j] for j, k in enumerate(names)})
        i += 9 + n
    return blocks

frames = ase.io.read(dump, index=":", format="lammps-dump-text")
cols = dump_columns(dump)
assert len(frames) == F == len(cols), (len(frames), F)
for k, at in enumerate(frames):
    lx, ly, lz, off = box[k]
    cell = at.cell.array
    assert len(at) == N
    assert np.allclose([cell[0, 0], cell[1, 1], cell[2, 2]], [lx, ly, lz], rtol=0, atol=1e-12)
    tilt = cell[1, 0]
    # The tilt is the Lees-Edwards offset (up to a whole L_x: the same lattice).
    d = (tilt - off) / lx
    assert abs(d - round(d)) < 1e-12 and abs(tilt) <= lx / 2, (tilt, off, lx)
    assert cell[2, 0] == 0 and cell[2, 1] == 0 and cell[0, 1] == 0
    p = at.get_positions()
    shift = (p[:, 0] - pos[k, :, 0]) / lx  # moved into the cell by whole periods
    assert np.allclose(shift, np.round(shift), atol=1e-12), np.abs(shift - np.round(shift)).max()
    assert np.allclose(p[:, 1:], pos[k, :, 1:], rtol=0, atol=1e-12)
    frac = np.linalg.solve(cell.T, (p - at.get_celldisp().reshape(3)).T).T
    assert (frac[:, 0] >= -1e-12).all() and (frac[:, 0] < 1 + 1e-12).all()
    c = cols[k]
    q = np.stack([c["quatw"], c["quati"], c["quatj"], c["quatk"]], axis=1)
    assert np.allclose(q, quat[k], rtol=0, atol=1e-15)
    assert np.allclose(c["shapex"], radius) and np.allclose(c["shapez"], length)
    # The quaternion turns body z onto the stored axis.
    w, x, y, z = q.T
    u = np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=1)
    assert np.allclose(u, axes[k], atol=1e-12)
assert np.allclose(ase.io.read(last, format="lammps-dump-text").get_positions()[:, 1:],
                   pos[-1, :, 1:], atol=1e-12)

m = meshio.read(x1)
assert np.array_equal(m.points, pos[1])
assert np.array_equal(m.point_data["orientation"], axes[1])
assert np.array_equal(m.point_data["radius"], radius)
assert np.array_equal(m.point_data["length"], length)
assert m.cells[0].type == "vertex" and len(m.cells[0].data) == N

with meshio.xdmf.TimeSeriesReader(xall) as r:
    points, cells = r.read_points_cells()
    assert r.num_steps == F
    assert np.array_equal(points, pos[0])
    for k in range(F):
        t, pd, _ = r.read_data(k)
        assert t == strain[k], (t, strain[k])
        assert np.array_equal(pd["orientation"], axes[k])
print("readers agree with output.h5:", F, "frames of", N, "particles")
PYEOF
check "ASE and meshio read what output.h5 holds" test $? -eq 0

# Bad input: the message names the value and what is allowed.
"$RODFLOW" run "${SMALL[@]}" --snapshot-strain -1 > /dev/null 2> "$TMP/neg.err"
check "negative snapshot strain exits 2" test $? -eq 2
check "negative snapshot strain named" grep -q "snapshot-strain.*-1.*>= 0" "$TMP/neg.err"
"$RODFLOW" run "${SMALL[@]}" --snapshot-strain 1e-9 > /dev/null 2> "$TMP/tiny.err"
check "too many frames exits 2" test $? -eq 2
check "too many frames named" grep -q "at most 10000 configurations" "$TMP/tiny.err"
"$RODFLOW" export-snapshot --input "$TMP/output.h5" --format lammps --frame 4 \
  --out "$TMP/x.dump" 2> "$TMP/range.err"
check "frame out of range exits 2" test $? -eq 2
check "frame out of range named" grep -q "frame 4 is out of range.*4 frames (0 to 3)" "$TMP/range.err"
"$RODFLOW" export-snapshot --input "$TMP/plain.h5" --format xdmf --out "$TMP/x.xdmf" \
  2> "$TMP/none.err"
check "no snapshots exits 2" test $? -eq 2
check "no snapshots explained" grep -q "no snapshots.*--snapshot-strain" "$TMP/none.err"
"$RODFLOW" export-snapshot --input "$TMP/output.h5" --format pdb --out "$TMP/x" 2> "$TMP/fmt.err"
check "unknown format refused" test $? -ne 0

if ((fails)); then echo "$fails check(s) failed"; exit 1; fi
echo "all checks passed"
