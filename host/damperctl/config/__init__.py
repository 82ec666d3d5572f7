"""Configuration: YAML files and their schema checks, parameter files, errors, the project root."""
