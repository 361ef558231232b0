"""What a saved and loaded contact table may differ by from the table it was saved from
(format 6 keeps the force laws and patch logs as float32, contact_table.FILE_DTYPES: F^(2/3)
and the logs rounded to 6e-8 of themselves; measured 2e-8 on share and forces, 1.3e-6 on
area): switch share, forces (of the load), lengths (mm), pressure and area (relative)."""
FILE_SHARE, FILE_FORCE, FILE_MM, FILE_PATCH_REL = 1e-7, 1e-7, 1e-7, 1e-5
