"""Bridges to other controllers' gait files: readers (`info` for boost INFO) and, per format,
an importer to `.gait` source and an exporter from analyses (`ocs2`). See docs/bridges.md."""
