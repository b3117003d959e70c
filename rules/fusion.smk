# Stage rules: fusion (see CONTRIBUTING.md).
