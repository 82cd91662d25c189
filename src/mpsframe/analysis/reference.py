"""Reference data shipped with mpsframe (copied from shared/reference with their source lines)."""

from __future__ import annotations

from importlib.resources import files

import numpy as np


def _read(name):
    text = files("mpsframe").joinpath("data", name).read_text()
    lines = [l for l in text.splitlines() if l.strip() and not l.startswith("#")]
    header = lines[0].split(",")
    rows = [l.split(",") for l in lines[1:]]
    return header, rows


def martin_moyce_front():
    """(T, Z) of Martin & Moyce (1952) Table 2, n^2 = 2, a = 2.25 in.

    T = t sqrt(2 g / a), Z = x_front / a. Source: TormodLandet/Ocellaris
    scripts/plot_dam_break.py @ 6b4b2515 (see the file header).
    """
    _, rows = _read("martin_moyce_1952_n2_2_a2.25in_front_table2_ocellaris.csv")
    a = np.array(rows, float)
    return a[:, 0], a[:, 1]


def martin_moyce_height():
    """(tau, eta) of Martin & Moyce (1952) Table 6: tau = t sqrt(g/a), eta = h / (n^2 a)."""
    _, rows = _read("martin_moyce_1952_n2_2_a2.25in_height_table6_ocellaris.csv")
    a = np.array(rows, float)
    return a[:, 0], a[:, 1]


def bingham_poiseuille_table():
    """Rows (B, s, u*) of the analytic Bingham plane Poiseuille profile (Q_total rows dropped)."""
    _, rows = _read("analytic_bingham_plane_poiseuille.csv")
    return np.array([[float(r[0]), float(r[1]), float(r[2])] for r in rows if r[1] != "Q_total"])


def kaolinite_table():
    """Averages of the seed's Table 4-1/4-2: {cv_percent: dict(mu_B, tau_B, density, small_shear_rate)}."""
    text = files("mpsframe").joinpath("data", "kaolinite_rheology_table4-1.csv").read_text()
    out = {}
    for line in text.splitlines():
        if line.startswith("# ") and line[2:4].isdigit():
            cv, mu, _, tau, _, rho, gdot = line[2:].split(",")
            out[int(cv)] = dict(mu_B=float(mu), tau_B=float(tau), density=float(rho), small_shear_rate=float(gdot))
    return out


# ---------------------------------------------------------------------------
# Impact pressures: Lobovsky et al. (2014) and SPHERIC test 2 (Kleefsman et al. 2005)
# ---------------------------------------------------------------------------
LOBOVSKY_SOURCE = ("Lobovsky, Botia-Vera, Castellana, Mas-Soler & Souto-Iglesias (2014), J. Fluids Struct. "
                   "48:407-434, H = 300 mm; curves as digitised in PySPH (pysph/examples/db_exp_data.py)")

#: Lobovsky et al. (2014), the H = 300 mm case: column H high and 2H long at the upstream wall of a tank
#: 1.61 m long; pressure sensors on the downstream wall, centred at these heights above the bed [m]
LOBOVSKY_H300 = {
    "H": 0.3,
    "column_length": 0.6,
    "tank_length": 1.61,
    "sensor_z": {"1": 0.003, "3": 0.03, "4": 0.08},
}

SPHERIC_TEST2_SOURCE = ("Kleefsman, Fekken, Veldman, Iwanowski & Buchner (2005), J. Comput. Phys. 206:363-393; "
                        "SPHERIC test 2 (Issa & Violeau 2006), experimental record test_case_2_exp_data (MARIN)")

#: SPHERIC test 2 geometry [m]. x along the tank from the wall on the box side (x = 0) to the wall behind
#: the reservoir (x = 3.22), y across, z up. The sensors P1-P4 sit on the box face toward the reservoir
#: (x = 0.8245), P5-P8 on the box top (z = 0.161), all at y = 0.295 + 0.176 = 0.471 (0.176 from the box's
#: side edge, the test-case document's Figure 7). The record's H columns are mapped by what they show
#: (the document's labels contradict the data): H4 is the reservoir probe, H1 the one nearest the door,
#: H2 the middle one, H3 the one behind the box; all on the centre line y = 0.5.
SPHERIC_TEST2 = {
    "tank": (3.22, 1.0, 1.0),
    "column": {"lo": (1.992, 0.0, 0.0), "hi": (3.22, 1.0, 0.55)},
    "box": {"lo": (0.6635, 0.295, 0.0), "hi": (0.8245, 0.698, 0.161)},
    "pressure_sensors": {
        "P1": (0.8245, 0.471, 0.021), "P2": (0.8245, 0.471, 0.061),
        "P3": (0.8245, 0.471, 0.101), "P4": (0.8245, 0.471, 0.141),
        "P5": (0.8035, 0.471, 0.161), "P6": (0.7635, 0.471, 0.161),
        "P7": (0.7235, 0.471, 0.161), "P8": (0.6835, 0.471, 0.161),
    },
    "wave_gauges": {"H1": (1.488, 0.5), "H2": (0.992, 0.5), "H3": (0.496, 0.5), "H4": (2.638, 0.5)},
}


def lobovsky_pressure():
    """The experimental pressure curves of Lobovsky et al. (2014), H = 300 mm, sensors 1, 3, 4.

    p* = p / (rho g H) against t* = t sqrt(g/H), as digitised (PySPH's
    ``db_exp_data.py``); a steep rise is drawn as several points at one time,
    kept in the file's order.

    Returns
    -------
    dict of str -> xarray.DataArray
        Sensor name ("1", "3", "4") -> p* (dimensionless) on the coordinate
        ``t_star``; attrs ``source``, ``sensor``, ``z`` (sensor centre above
        the bed [m]) and ``H`` [m].
    """
    import xarray as xr

    _, rows = _read("lobovsky2014_h300_sensors_1_3_4_digitised.csv")
    out = {}
    for name, z in LOBOVSKY_H300["sensor_z"].items():
        a = np.array([[float(r[1]), float(r[2])] for r in rows if r[0] == name])
        out[name] = xr.DataArray(a[:, 1], coords={"t_star": ("t_star", a[:, 0], {"long_name": "t sqrt(g/H)", "units": "1"})},
                                 dims="t_star", name=f"p_star_{name}",
                                 attrs={"long_name": "p / (rho g H)", "units": "1", "source": LOBOVSKY_SOURCE,
                                        "sensor": name, "z": z, "H": LOBOVSKY_H300["H"]})
    return out


def spheric_test2_experiment():
    """The experimental record of SPHERIC test 2 (Kleefsman et al. 2005), 0 to 7.39 s at about 1 kHz.

    Pressures as recorded: they carry the sensors' offset of a few tens of Pa
    before the water arrives (:func:`mpsframe.analysis.impact.remove_offset`).

    Returns
    -------
    xarray.Dataset
        Coordinate ``t`` [s]; ``P1`` .. ``P8`` [Pa] with attr ``position``
        (x, y, z) [m]; ``H1`` .. ``H4`` [m] (water height) with ``position``
        (x, y) [m] (mapping in :data:`SPHERIC_TEST2`); attrs ``source``.
    """
    import xarray as xr

    header, rows = _read("spheric_test2_kleefsman2005_experiment.csv")
    a = np.array(rows, float)
    ds = xr.Dataset(coords={"t": ("t", a[:, 0], {"units": "s", "long_name": "time after the door opened"})},
                    attrs={"source": SPHERIC_TEST2_SOURCE})
    for k, name in enumerate(header[1:], 1):
        if name.startswith("P"):
            attrs = {"units": "Pa", "long_name": f"pressure {name}", "position": SPHERIC_TEST2["pressure_sensors"][name]}
        else:
            attrs = {"units": "m", "long_name": f"water height {name}", "position": SPHERIC_TEST2["wave_gauges"][name]}
        ds[name] = ("t", a[:, k], attrs)
    return ds
