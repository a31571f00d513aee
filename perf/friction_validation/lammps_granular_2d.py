"""The lines every 2D granular LAMMPS deck here shares (docs/granular.md, "The same model in LAMMPS")."""

# Disks in 2D: z periodic and thin; ghosts carry velocities (granular pairs read them); each pair once.
SETUP = """units si
dimension 2
atom_style sphere
atom_modify map array
boundary f f p
newton off
comm_modify vel yes
"""


def granular_fixes(kn, kt, gamma_n, gamma_t, mu, extra=""):
    """Solid disks (I = ½ m r²), the frictional floor y = 0, then the 2D constraint: enforce2d last,
    after every fix that adds a force. gamma_n, gamma_t are per effective mass (1/s)."""
    return (f"fix move all nve/sphere disc\n{extra}"
            f"fix floor all wall/gran hooke/history {kn!r} {kt!r} {gamma_n!r} {gamma_t!r} {mu!r} 1 yplane 0.0 NULL\n"
            "fix flat all enforce2d\n")
