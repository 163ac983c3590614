#!/usr/bin/python3
"""h5py alone reads a ledger: the index table, a state through the index's
external links, the record, the provenance, and the XDMF sidecar's datasets.

Usage: h5py_test.py PATH/TO/ledger_hash_tool
Exit 77 (CTest: skipped) only when h5py cannot be imported.
"""
import json
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

try:
    import h5py
    import numpy as np
except ImportError as e:  # pragma: no cover
    print(f"SKIP: python3-h5py is not installed ({e}); apt-get install python3-h5py")
    sys.exit(77)


def main() -> int:
    tool = sys.argv[1]
    with tempfile.TemporaryDirectory(prefix="jamlab-h5py-") as tmp:
        led = os.path.join(tmp, "py.ledger")
        out = subprocess.run([tool, "write", led, "200", "5", "3"], check=True, capture_output=True, text=True)
        want = json.loads(out.stdout)

        # Open the index from another working directory: links are relative to the index.
        os.chdir("/")
        with h5py.File(os.path.join(led, "index.h5"), "r") as f:
            assert f.attrs["jamlab_format"] == 1
            assert f.attrs["ledger_id"].decode() == want["ledger_id"]
            steps = f["steps"][:]
            assert len(steps) == want["steps"], steps
            assert list(steps["step"]) == [0, 1, 2, 3]
            assert list(steps["parent_step"]) == [-1, 0, 1, 2]
            assert list(steps["grains"]) == [200, 199, 198, 197]
            # the hash chain, as stored
            for k in range(1, 4):
                assert steps["parent_hash"][k] == steps["step_hash"][k - 1]
            assert steps["state_hash"][3].decode() == want["last_state_hash"]
            assert np.isclose(steps["phi_after"][2], 0.603)
            assert steps["removed_id"][0] == -1 and steps["removed_id"][3] == 103
            assert steps["certificate_passed"].dtype == np.int8

            # A state through the external link.
            g = f["states/000003/particles/grains"]
            pos = g["position/value"][0]
            assert pos.shape == (197, 3), pos.shape
            assert pos.dtype == np.float64
            assert list(pos[0]) == want["last_position0"], (list(pos[0]), want["last_position0"])
            assert g["id/value"][0][0] == want["last_id0"]
            assert g["id/value"].fillvalue == -1
            assert g["orientation/value"].shape == (1, 197, 4)
            assert (g["orientation/value"][0][:, 0] == 1.0).all()  # spheres: identity, scalar first
            assert g["radius/value"][0].shape == (197,)
            assert g["position/value"].attrs["unit"].decode() == "m"
            assert g["velocity/step"][0] == g["position/step"][0]
            assert g["box"].attrs["dimension"] == 3
            assert [b.decode() for b in g["box"].attrs["boundary"]] == ["periodic", "periodic", "none"]
            assert list(g["box/edges"][:]) == [0.08, 0.08, 0.3]

            st = f["states/000003"]
            assert list(st["h5md"].attrs["version"]) == [1, 1]
            assert st["h5md/creator"].attrs["name"].decode() == "jamlab"
            assert "dem" in st["h5md/modules"]
            r = st["restart"]
            assert r["pair_springs/ids"].shape == (want["last_pair_springs"], 2)
            assert r["pair_springs/spring"].shape == (want["last_pair_springs"], 3)
            assert r["force"].shape == (197, 3)
            assert r.attrs["rng_seed"] == 7 and r.attrs["rng_purpose"] == 2
            rec = st["record"]
            assert rec.attrs["step"] == 3
            assert rec.attrs["step_hash"].decode() == steps["step_hash"][3].decode()
            assert json.loads(rec["parameters"][()].decode())["seed"] == 5
            assert rec.attrs["code_revision"].decode() != ""

            # Step 0 carries the optional contact numbers.
            assert (f["states/000000/particles/grains/contact_number/value"][0][:9] == np.arange(9)).all()

            # Provenance through the ledger link.
            pv = f["ledger/provenance"]
            assert pv.attrs["format_version"] == 1
            assert "-ffp-contract=off" in pv.attrs["compiler_flags"].decode()
            assert json.loads(f["ledger/config"][()].decode())["protocol"] == "removal"

        # XDMF: every HDF reference names an existing dataset of the stated shape.
        xdmf = os.path.join(tmp, "py.xdmf")
        subprocess.run([tool, "xdmf", led, xdmf, "3"], check=True)
        root = ET.parse(xdmf).getroot()
        refs = [d for d in root.iter("DataItem") if d.get("Format") == "HDF"]
        assert len(refs) >= 4 * 6, len(refs)
        for d in refs:
            fname, path = d.text.strip().split(":")
            with h5py.File(os.path.join(tmp, fname), "r") as h:
                shape = tuple(int(x) for x in d.get("Dimensions").split())
                assert h[path].shape == shape, (fname, path, h[path].shape, shape)
    print("h5py read the index, a state, the record, provenance and the XDMF references")
    return 0


if __name__ == "__main__":
    sys.exit(main())
