"""Values the thesis reports, keyed by table and row, each with its section.

The report and the tables read the thesis's figures from here, so that a thesis value is
typed once and compared with ours by the pipeline (Ahmad, "Machine Learning based
Mountainous Skyline Detection and Visual Geo-Localization").
"""

__all__ = ["TABLE_6", "SEGMENT_THESIS_ROW"]

#: Tables 6.1 (6.3.3, "raw"), 6.2 (6.3.5, "pp1") and 6.3 (6.3.6, "pp2"): approach ->
#: (accuracy, pixel distance mean, pixel distance std), on its 2895 Flickr Alps photos.
TABLE_6 = {
    "raw": {
        "FCN8s-Pascal": (0.9083, 29.886, 50.721), "FCN16s-Pascal": (0.9071, 30.187, 50.616),
        "FCN32s-Pascal": (0.9015, 31.160, 50.714), "FCN8s-SiftFlow-g": (0.9266, 37.028, 56.481),
        "FCN8s-SiftFlow-s": (0.9438, 37.937, 67.608), "Horizon-ALE-CH1": (0.9428, 44.669, 87.430),
        "Horizon-DCSI-CH1": (0.8756, 99.425, 160.516), "SegNet-CH1": (0.8290, 90.385, 81.528),
        "FCN8s-SiftFlow-s-CH1": (0.9379, 61.502, 96.006), "FCN8s-Pascal-CH1": (0.9285, 68.283, 97.626),
    },
    "pp1": {
        "FCN8s-Pascal": (0.9108, 32.161, 57.510), "FCN16s-Pascal": (0.9086, 32.888, 58.193),
        "FCN32s-Pascal": (0.9011, 33.534, 57.588), "FCN8s-SiftFlow-g": (0.9296, 34.975, 53.334),
        "FCN8s-SiftFlow-s": (0.9446, 31.399, 55.052), "Horizon-ALE-CH1": (0.9403, 43.959, 86.038),
        "Horizon-DCSI-CH1": (0.8727, 99.742, 160.252), "SegNet-CH1": (0.8279, 114.893, 99.021),
        "FCN8s-SiftFlow-s-CH1": (0.9421, 37.947, 69.435), "FCN8s-Pascal-CH1": (0.9351, 41.596, 71.707),
    },
    "pp2": {
        "FCN8s-Pascal": (0.9551, 32.161, 57.510), "FCN16s-Pascal": (0.9539, 32.888, 58.193),
        "FCN32s-Pascal": (0.9520, 33.534, 57.588), "FCN8s-SiftFlow-g": (0.9491, 34.975, 53.334),
        "FCN8s-SiftFlow-s": (0.9563, 31.399, 55.052), "Horizon-ALE-CH1": (0.9411, 43.959, 86.038),
        "Horizon-DCSI-CH1": (0.8743, 99.742, 160.252), "SegNet-CH1": (0.8437, 114.893, 99.021),
        "FCN8s-SiftFlow-s-CH1": (0.9486, 37.947, 69.435), "FCN8s-Pascal-CH1": (0.9432, 41.596, 71.707),
    },
}
#: our chapter-6 method -> the thesis row it reproduces (the CH1-trained / fine-tuned one)
#: (FCN-16s / 32s were not fine-tuned in the thesis: their only rows are the Pascal ones)
SEGMENT_THESIS_ROW = {"dcsi": "Horizon-DCSI-CH1", "ale": "Horizon-ALE-CH1",
                      "fcn8s": "FCN8s-Pascal-CH1", "fcn16s": "FCN16s-Pascal", "fcn32s": "FCN32s-Pascal",
                      "segnet": "SegNet-CH1"}
