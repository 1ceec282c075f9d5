"""Point-mass, rigid-body and spherical-coordinate equations of motion, written once with CasADi."""
