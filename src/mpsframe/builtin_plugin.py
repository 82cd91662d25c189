"""The built-in components, registered through the public hook like any plugin."""

from mpsframe.hookspecs import hookimpl


@hookimpl
def mpsframe_register(registry):
    from mpsframe.boundaries.wall import WallBoundary
    from mpsframe.kernels.builtin import BUILTIN_KERNELS
    from mpsframe.pressure.eos import EOSSolver
    from mpsframe.pressure.ppe import PPESolver
    from mpsframe.probes.basic import FrontProbe, TankProbe
    from mpsframe.probes.number_density import NumberDensityErrorProbe
    from mpsframe.scenes.tanks import DamBreak, Hydrostatic
    from mpsframe.viscosity.newtonian import NewtonianViscosity, NoViscosity

    for k in BUILTIN_KERNELS:
        registry.add("kernel", k)
    registry.add("pressure", EOSSolver)
    registry.add("pressure", PPESolver)
    registry.add("viscosity", NoViscosity)
    registry.add("viscosity", NewtonianViscosity)
    registry.add("boundary", WallBoundary)
    registry.add("scene", DamBreak)
    registry.add("scene", Hydrostatic)
    registry.add("probe", FrontProbe)
    registry.add("probe", TankProbe)
    registry.add("probe", NumberDensityErrorProbe)
    # sensors: time series on their own sampling interval
    from mpsframe.probes.force_sensor import ForceSensor
    from mpsframe.probes.pressure_sensor import PressureSensor
    from mpsframe.probes.wave_gauge import WaveGauge

    registry.add("probe", PressureSensor)
    registry.add("probe", WaveGauge)
    registry.add("probe", ForceSensor)
    # stabilisers and pressure-gradient forms
    from mpsframe.stabilisation.artificial_viscosity import ArtificialViscosity
    from mpsframe.stabilisation.collision import Collision
    from mpsframe.stabilisation.gradient import CorrectedGradient, DifferenceGradient, SymmetricGradient
    from mpsframe.stabilisation.shifting import ParticleShifting

    for g in (DifferenceGradient, CorrectedGradient, SymmetricGradient):
        registry.add("gradient", g)
    for s in (ArtificialViscosity, Collision, ParticleShifting):
        registry.add("stabiliser", s)
    # rheology: non-Newtonian models, periodic boundary, plane channel, probes
    from mpsframe.boundaries.periodic import PeriodicBoundary
    from mpsframe.probes.rheology import ChannelProfileProbe, RunoutProbe
    from mpsframe.scenes.channel import Channel
    from mpsframe.viscosity.rheology import BinghamViscosity, CrossViscosity

    registry.add("viscosity", CrossViscosity)
    registry.add("viscosity", BinghamViscosity)
    registry.add("boundary", PeriodicBoundary)
    registry.add("scene", Channel)
    registry.add("probe", RunoutProbe)
    registry.add("probe", ChannelProfileProbe)
    # open boundaries: inflow, outflow, storage pool, open-channel scenes and probes
    from mpsframe.boundaries.open import InflowBoundary, OutflowBoundary
    from mpsframe.probes.open_channel import DischargeProbe, FreeSurfaceProbe, VelocityProfileProbe
    from mpsframe.scenes.open_channel import IceSheet, OpenChannel

    registry.add("boundary", InflowBoundary)
    registry.add("boundary", OutflowBoundary)
    registry.add("scene", OpenChannel)
    registry.add("scene", IceSheet)
    registry.add("probe", VelocityProfileProbe)
    registry.add("probe", FreeSurfaceProbe)
    registry.add("probe", DischargeProbe)
    from mpsframe.analysis.metric_plugins import BUILTIN_METRICS

    for m in BUILTIN_METRICS:
        registry.add("metric", m)
    # turbulence: sub-particle-scale eddy viscosity; log-law bed; periodic free-surface channel
    from mpsframe.boundaries.log_law import LogLawBed
    from mpsframe.scenes.periodic_channel import FreeSurfaceChannel
    from mpsframe.turbulence.sps import NoTurbulence, SPSTurbulence

    registry.add("turbulence", NoTurbulence)
    registry.add("turbulence", SPSTurbulence)
    registry.add("boundary", LogLawBed)
    registry.add("scene", FreeSurfaceChannel)
    # a layout made elsewhere: the initial particles read from a file
    from mpsframe.io.particles_scene import ParticlesFromFile

    registry.add("scene", ParticlesFromFile)
    # any geometry: shapes, CSG and STL/OBJ meshes
    from mpsframe.scenes.geometry.scene import GeometryScene

    registry.add("scene", GeometryScene)
