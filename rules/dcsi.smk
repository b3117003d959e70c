# Stage rules: dcsi (see CONTRIBUTING.md).
