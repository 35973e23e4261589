# Robot controller settings for `wcs push` (KukaVarProxy / C3 Bridge on the KRC, TCP, big-endian).
controller:
  host: null                 # the KRC's address, e.g. set on the command line with --host
  port: 7000
  timeout_s: 3.0             # every socket operation times out after this
  allowed_base_indices: []   # BASE_DATA indices `wcs push` may overwrite, e.g. [5]; empty = none
  read_back_tolerance_mm: 0.005
  read_back_tolerance_deg: 0.001
