"""The BEM pipeline: bodies, the hydrodynamic configuration, the Capytaine solve, the database file and its reader."""
