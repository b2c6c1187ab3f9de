"""vivsim: vortex-induced vibration of a spring-mounted cylinder and its active control.

Reproduces Ilbeigi, Bagherzadeh & Sharifi (2025), Physics of Fluids 37, 017150.
"""

__version__ = "0.1.0"
