"""Values the thesis reports, keyed by table and row, each with its section.

The report and the tables read the thesis's figures from here, so that a thesis value is
typed once and compared with ours by the pipeline (Ahmad, "Machine Learning based
Mountainous Skyline Detection and Visual Geo-Localization").
"""

__all__ = [
    "TABLE_4_1",
    "TABLE_4_2",
    "TABLE_4_3",
    "TABLES_4_4_TO_4_6",
    "TABLE_4_7",
    "FIGURE_4_12",
    "NO_HORIZON_5_1",
    "PARTIAL_5_2",
    "TABLE_6",
    "SEGMENT_THESIS_ROW",
    "TABLE_7_1",
    "TABLE_7_2",
]

#: Table 4.1 (4.2.1): average % reduction in the number of edges of the MSEE image
#: against plain Canny, per data set.
TABLE_4_1 = {"basalt": 66.37, "web": 43.45}

#: Table 4.2 (4.2.2): 5-fold cross validation of the edge classifiers on Basalt Hills,
#: descriptor -> (%FN mean, %FN std, %FP mean, %FP std).
TABLE_4_2 = {
    "sift": (1.0224, 0.7890, 17.8090, 5.6089),
    "lbp": (5.0332, 8.3747, 10.6366, 8.0770),
    "hog": (2.3285, 2.3498, 11.2331, 5.6616),
    "sift-lbp": (0.6915, 1.1827, 10.6065, 5.8949),
    "sift-hog": (0.6624, 0.7436, 11.0801, 5.1797),
    "lbp-hog": (3.3647, 3.6415, 10.0737, 6.394),
    "sift-lbp-hog": (7.1887, 8.1177, 4.8302, 4.0438),
}

#: Table 4.3 (4.2.3): eq. 4.1 error of Lie et al. and the nodal costs of 3.3, method ->
#: (Basalt Hills mean, std, Web mean, std), pixels.
TABLE_4_3 = {
    "lie": (5.5548, 9.4599, 9.1500, 17.9195),
    "gr": (3.9908, 6.3530, 11.8641, 26.8084),
    "cls_edges": (0.5783, 1.0227, 0.8698, 1.0366),
    "cls_scores": (0.4124, 0.8120, 0.9704, 1.5698),
    "cls_scores_gr": (0.4358, 0.8124, 1.3016, 3.9814),
}

#: Tables 4.4 (4.3.1), 4.5 (4.5.1) and 4.6 (4.5.5): approach -> (Basalt Hills mu, sigma,
#: Web mu, sigma) of the eq. 4.1 error, pixels.
TABLES_4_4_TO_4_6 = {
    "table_4_4": {
        "Lie et al. [3]": (5.55, 9.46, 9.15, 17.92),
        "G_r": (3.99, 6.35, 11.86, 26.81),
        "SVM-mDCSI": (1.01, 0.29, 1.28, 1.20),
        "CNN-mDCSI": (0.75, 0.23, 1.41, 1.49),
    },
    "table_4_5": {
        "SIFT+HOG Edges": (0.57, 1.02, 0.87, 1.03),
        "SIFT+HOG Scores": (0.41, 0.81, 0.97, 1.57),
        "SIFT+HOG Scores + G_r": (0.43, 0.81, 1.30, 3.98),
        "SVM-mDCSI": (1.01, 0.29, 1.28, 1.20),
        "CNN-mDCSI": (0.75, 0.23, 1.41, 1.49),
    },
    "table_4_6": {
        "SIFT+HOG Edges": (0.57, 1.02, 0.87, 1.03),
        "SVM-mDCSI": (1.01, 0.29, 1.28, 1.20),
        "SVM-DCSI+G_r": (0.60, 0.29, 4.86, 15.98),
        "SVM-DCSI+MSEE Edges": (0.73, 0.32, 0.85, 0.89),
        "SVM-DCSI+Canny Edges": (0.77, 0.35, 0.78, 0.76),
    },
}

#: Table 4.7 (4.5.7): verification of the Switzerland paths by Web-trained Gaussian
#: classifiers, per cent; classifier -> rates.
TABLE_4_7 = {
    "1d_mean": {"TP": 92.42, "TN": 50.75, "FP": 49.25, "FN": 7.57},
    "1d_std": {"TP": 93.18, "TN": 82.09, "FP": 17.91, "FN": 6.81},
    "2d_mean_std": {"TP": 89.39, "TN": 82.09, "FP": 17.91, "FN": 10.60},
}

#: Figure 4.12 (4.5.6): the fusion SVM-DCSI + Canny edges on the Switzerland (CH1) set:
#: 45 % of its 203 images with a sub-pixel error, 67 % under 5 px.
FIGURE_4_12 = {"share_subpixel_pct": 45.0, "share_below_5px_pct": 67.0, "images": 203.0}

#: 5.1.1: the paths of all 40 images without a horizon were classified faulty.
NO_HORIZON_5_1 = {"rejected_pct": 100.0, "images": 40}

#: 5.2.1: "successfully find the partial horizon in 35 of them" (40 images).
PARTIAL_5_2 = {"found": 35, "images": 40}

#: Tables 6.1 (6.3.3, "raw"), 6.2 (6.3.5, "pp1") and 6.3 (6.3.6, "pp2"): approach ->
#: (accuracy, pixel distance mean, pixel distance std), on its 2895 Flickr Alps photos.
TABLE_6 = {
    "raw": {
        "FCN8s-Pascal": (0.9083, 29.886, 50.721),
        "FCN16s-Pascal": (0.9071, 30.187, 50.616),
        "FCN32s-Pascal": (0.9015, 31.160, 50.714),
        "FCN8s-SiftFlow-g": (0.9266, 37.028, 56.481),
        "FCN8s-SiftFlow-s": (0.9438, 37.937, 67.608),
        "Horizon-ALE-CH1": (0.9428, 44.669, 87.430),
        "Horizon-DCSI-CH1": (0.8756, 99.425, 160.516),
        "SegNet-CH1": (0.8290, 90.385, 81.528),
        "FCN8s-SiftFlow-s-CH1": (0.9379, 61.502, 96.006),
        "FCN8s-Pascal-CH1": (0.9285, 68.283, 97.626),
    },
    "pp1": {
        "FCN8s-Pascal": (0.9108, 32.161, 57.510),
        "FCN16s-Pascal": (0.9086, 32.888, 58.193),
        "FCN32s-Pascal": (0.9011, 33.534, 57.588),
        "FCN8s-SiftFlow-g": (0.9296, 34.975, 53.334),
        "FCN8s-SiftFlow-s": (0.9446, 31.399, 55.052),
        "Horizon-ALE-CH1": (0.9403, 43.959, 86.038),
        "Horizon-DCSI-CH1": (0.8727, 99.742, 160.252),
        "SegNet-CH1": (0.8279, 114.893, 99.021),
        "FCN8s-SiftFlow-s-CH1": (0.9421, 37.947, 69.435),
        "FCN8s-Pascal-CH1": (0.9351, 41.596, 71.707),
    },
    "pp2": {
        "FCN8s-Pascal": (0.9551, 32.161, 57.510),
        "FCN16s-Pascal": (0.9539, 32.888, 58.193),
        "FCN32s-Pascal": (0.9520, 33.534, 57.588),
        "FCN8s-SiftFlow-g": (0.9491, 34.975, 53.334),
        "FCN8s-SiftFlow-s": (0.9563, 31.399, 55.052),
        "Horizon-ALE-CH1": (0.9411, 43.959, 86.038),
        "Horizon-DCSI-CH1": (0.8743, 99.742, 160.252),
        "SegNet-CH1": (0.8437, 114.893, 99.021),
        "FCN8s-SiftFlow-s-CH1": (0.9486, 37.947, 69.435),
        "FCN8s-Pascal-CH1": (0.9432, 41.596, 71.707),
    },
}
#: our chapter-6 method -> the thesis row it reproduces (the CH1-trained / fine-tuned one)
#: (FCN-16s / 32s were not fine-tuned in the thesis: their only rows are the Pascal ones)
SEGMENT_THESIS_ROW = {
    "dcsi": "Horizon-DCSI-CH1",
    "ale": "Horizon-ALE-CH1",
    "fcn8s": "FCN8s-Pascal-CH1",
    "fcn16s": "FCN16s-Pascal",
    "fcn32s": "FCN32s-Pascal",
    "segnet": "SegNet-CH1",
}


#: Table 7.1 (7.2.2): vertical distance (px) between the true and the projected skylines.
TABLE_7_1 = {"mean": 10.27, "std": 23.91}
#: Table 7.2 (7.2.2): alignment error (degrees) of the orientation angles. It lists "X-,
#: Y- and Z-angle"; we read them in the order of the thesis's orientation vector
#: X = [u, v, w] = [yaw, pitch, roll] (7.1.3): angle -> (thesis label, mean, std).
TABLE_7_2 = {
    "yaw": ("X-angle", 1.43, 3.19),
    "pitch": ("Y-angle", 3.32, 8.09),
    "roll": ("Z-angle", 0.86, 1.47),
}
