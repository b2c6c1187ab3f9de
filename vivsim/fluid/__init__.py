"""Fluid models behind one interface (vivsim.fluid.base.FluidModel), chosen by
`fluid.model` from the registry (vivsim.fluid.registry). Each model is a folder that owns
its keys, its kernels and its registry entry: `navier_stokes/` and `wake_oscillator/`.
"""
