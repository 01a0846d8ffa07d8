/* mcap_crc32.h - the CRC-32 of the MCAP format (IEEE 802.3, reflected,
 * polynomial 0xEDB88320, as zlib's crc32()): chunk, data section and
 * summary checksums. Incremental: start at 0 and feed the bytes in pieces.
 */
#ifndef MCAP_CRC32_H
#define MCAP_CRC32_H

#include <stddef.h>
#include <stdint.h>

/* The CRC of the bytes so far (crc: 0 for none) extended by data[0..len). */
uint32_t mcap_crc32(uint32_t crc, const void *data, size_t len);

#endif /* MCAP_CRC32_H */
