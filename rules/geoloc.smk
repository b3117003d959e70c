# Stage rules: geoloc (see CONTRIBUTING.md).
