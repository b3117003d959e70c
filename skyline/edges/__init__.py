"""Edge-based detection: Canny, MSEE, key points, SIFT / LBP / HOG features, the edge
classifier, Lie et al. and the nodal costs (thesis chapter 2, 3.1-3.3)."""
