"""An XDMF file over a split-bottom run's coarse fields, so that ParaView shows them.

One rectilinear grid per measurement window (a temporal collection, time = lambda at the window's
end), cells = the (x, z) field cells, y averaged out: ParaView draws the x-z plane as its x-y
plane (its "y" is the cell's z). Cell data: v (vector, m/s), sigma (tensor, Pa), mass (kg).
The heavy data stay in run.h5 (referenced, not copied).
"""
import os

import h5py
import numpy as np


def _edges(centres, d):
    return np.concatenate([centres - 0.5 * d, [centres[-1] + 0.5 * d]])


def write_fields_xdmf(h5path, out):
    """Writes <out> (an .xdmf) for the /fields of h5path; returns the number of windows."""
    rel = os.path.relpath(os.path.abspath(h5path), os.path.dirname(os.path.abspath(out)))
    with h5py.File(h5path, "r") as f:
        g = f["fields"]
        x, z = g["x"][...], g["z"][...]
        dx = float(g.attrs["dx"]) if "dx" in g.attrs else float(x[1] - x[0])
        dz = float(g.attrs["dz"]) if "dz" in g.attrs else float(z[1] - z[0])
        wins = sorted((k for k in g if k.startswith("window_")), key=lambda k: int(k.split("_")[1]))
        info = [(k, float(g[k].attrs.get("lambda_end", i + 1)), k + "/sigma" in g) for i, k in enumerate(wins)]
    nz, nx = len(z), len(x)
    ex, ez = " ".join(f"{v:.9g}" for v in _edges(x, dx)), " ".join(f"{v:.9g}" for v in _edges(z, dz))
    L = ['<?xml version="1.0" ?>', '<!DOCTYPE Xdmf SYSTEM "Xdmf.dtd" []>', '<Xdmf Version="3.0">', ' <Domain>',
         '  <Grid Name="fields" GridType="Collection" CollectionType="Temporal">']
    for k, lam, has_sigma in info:
        L += [f'   <Grid Name="{k}" GridType="Uniform">', f'    <Time Value="{lam:.6g}"/>',
              f'    <Topology TopologyType="2DRectMesh" Dimensions="{nz + 1} {nx + 1}"/>',
              '    <Geometry GeometryType="VXVY">',
              f'     <DataItem Format="XML" NumberType="Float" Precision="8" Dimensions="{nx + 1}">{ex}</DataItem>',
              f'     <DataItem Format="XML" NumberType="Float" Precision="8" Dimensions="{nz + 1}">{ez}</DataItem>',
              '    </Geometry>']
        fields = [("v", "Vector", f"{nz} {nx} 3"), ("mass", "Scalar", f"{nz} {nx}")]
        if has_sigma:
            fields.append(("sigma", "Tensor", f"{nz} {nx} 3 3"))
        for name, kind, dims in fields:
            L += [f'    <Attribute Name="{name}" AttributeType="{kind}" Center="Cell">',
                  f'     <DataItem Format="HDF" NumberType="Float" Precision="8" Dimensions="{dims}">'
                  f'{rel}:/fields/{k}/{name}</DataItem>', '    </Attribute>']
        L += ['   </Grid>']
    L += ['  </Grid>', ' </Domain>', '</Xdmf>', '']
    tmp = out + ".part"
    with open(tmp, "w") as fh:
        fh.write("\n".join(L))
    os.replace(tmp, out)
    return len(info)
