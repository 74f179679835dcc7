# The seed paper's 5 x 8 lake (its Figure 3), reconstructed from its published routes.
# The image's top row is the paper's row 0, so paper cell (r, c) is grid cell (x = c, y = 4 - r).
image: paper_lake.pgm
mode: trinary
resolution: 1.0
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.25
