# no pre-training: exports the seeded random initialisation
name: none
