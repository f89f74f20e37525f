# qloss_io: file formats and safe writes (JSON, safetensors, CRC-32, atomic files, folder locks,
# file bytes). Depends on core/error.h only; qloss_core_base links it for every layer above.
add_library(qloss_io STATIC
  crc32.cpp
  json.cpp
  atomic_file.cpp
  folder_lock.cpp
  file_bytes.cpp
  safetensors.cpp
)
