"""Co-simulation studies of the flexjoint FMUs with fmpy as the master."""
