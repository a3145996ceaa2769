"""A stranger's RTPS DATA_FRAG submessages, sent by hand over UDP to a DDS participant's
discovery ports on loopback: each opens a sample of a declared size (sampleSize, up to 4 GiB)
with one 1 KiB fragment and never sends the rest. RustDDS 0.15.1 allocated and zeroed the
declared size for each before any data arrived; the node's patch bounds it (docs/decisions/
0017-a-bounded-fragment-assembler.md). Run it inside the test's network namespace only.

    python3 forge_datafrag.py --sizes 536870912x6 62914560x8 [--ports 7410 7400]
"""

import argparse
import os
import socket
import struct
import time

DATA_FRAG = 0x16
LITTLE_ENDIAN = 0x01
SPDP_READER = bytes([0x00, 0x01, 0x00, 0xC7])
SPDP_WRITER = bytes([0x00, 0x01, 0x00, 0xC2])
FRAGMENT = 1024


def datafrag(prefix: bytes, sn: int, sample_size: int) -> bytes:
    """One RTPS message: the header and a DATA_FRAG carrying fragment 1 of sample `sn`."""
    header = b"RTPS" + bytes([2, 4, 0x01, 0x0F]) + prefix
    payload = bytes([0x00, 0x03, 0x00, 0x00]) + bytes(FRAGMENT - 4)  # PL_CDR_LE, then zeros
    body = struct.pack("<HH", 0, 28) + SPDP_READER + SPDP_WRITER
    body += struct.pack("<iI", sn >> 32, sn & 0xFFFFFFFF)
    body += struct.pack("<IHHI", 1, 1, FRAGMENT, sample_size)
    body += payload
    return header + struct.pack("<BBH", DATA_FRAG, LITTLE_ENDIAN, len(body)) + body


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", nargs="+", required=True, help="SIZExCOUNT: COUNT samples declaring SIZE bytes")
    p.add_argument("--ports", nargs="+", type=int, default=[7410, 7400], help="the participant's discovery ports")
    args = p.parse_args()
    prefix = os.urandom(12)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sn = 1
    sent = 0
    for spec in args.sizes:
        size, count = (int(v) for v in spec.split("x"))
        for _ in range(count):
            msg = datafrag(prefix, sn, size)
            for port in args.ports:
                sock.sendto(msg, ("127.0.0.1", port))
                sent += 1
            sn += 1
            time.sleep(0.05)
    print(f"sent {sent} forged DATA_FRAG messages")


if __name__ == "__main__":
    main()
