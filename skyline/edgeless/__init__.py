"""Edge-less detection: patches, SVM / CNN patch classifiers, the DCSI and mDCSI, and the
fusion with edges (thesis 3.4-3.5, 4.5.5)."""
