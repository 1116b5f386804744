"""The model: the embryo's body, its physics and one load step of a scene.

Owns, one module each:

- ``geometry``: the outline, the region and surface tags, foot points (xi, the shell
  normal), the smooth border, the minimal pin (numpy and scipy only);
- ``sections``: a material section from the mesh's node-line indices (numpy only);
- ``meshing``: the structured shell and ring with every node's node-line indices, the cache;
- ``body``: ``Body`` and ``load_body``, the dolfinx mesh with xi, e_n and the region weights;
- ``active``: the local frame, the wedge, Fa per region, the tau schedule;
- ``activation``: an activation field on the reference body (its profile, axial extent and onset)
  and the local magnitudes it gives;
- ``material``: the Neo-Hookean and Gent energies and stresses, the ``Material`` Protocol, the
  elastic energy on the full or the reduced volumetric rule;
- ``pressure``: the reduced rule's pressure that Newton carries (a ``solver`` NewtonState);
- ``tension``: a surface tension's energy on the current area (Nanson);
- ``forces``: the active forces (apical and basal tensions, the lateral stress) and the passive
  basal cortex as energies, from activation fields;
- ``yolk``: the yolk volume and its penalty or exact constraint (a ``solver`` Constraint);
- ``vitelline``: the rigid obstacles behind the ``Obstacle`` Protocol;
- ``contact``: the apical contact state and the null-space reduction (a ``solver`` Reduction);
- ``self_contact``: a surface touching another part of itself (a full ring's or body's flanks, a layered
  ring's basal surface; an energy term of the problem);
- ``smooth_surface``: the curved (PN) patch over each surface triangle, the 3D self-contact's
  ``shape: smooth``;
- ``jets``: values with exact gradients and Hessians through arithmetic (the edge-edge gaps), the
  C2 fade (numpy only);
- ``crossings``: where a 3D triangulated surface passes through itself (the crossing checks'
  state test; the edge-edge term's candidates);
- ``rotation_hold``: the spring on the rotation about the axis of a full body off the midline (an
  energy term of the problem);
- ``probes``: a surface's nodes gathered on every rank, and its sections;
- ``furrow``: h, g, closure and the cavity of a section (numpy only);
- ``export``: the tagged mesh for other tools (XDMF, VTU, Gmsh, Abaqus);
- ``simulation``: ``Simulation``, a scene's forms and fields and one load step of it.

Imports: ``config`` and ``solver`` of this package; never ``runs``, ``results``, ``study``,
``post`` or the command line. This package's ``__init__`` imports nothing, and the geometry,
the membrane's surfaces, the sections and the furrow shape import no dolfinx, MPI or scipy, so
the figures use them on results alone; every other module that imports dolfinx, PETSc or gmsh
imports ``solver`` (the gate: ``dolfinx_solver`` first) before them.
"""
