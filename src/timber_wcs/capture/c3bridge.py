"""Client for the KukaVarProxy / C3 Bridge protocol (TCP, default port 7000, big-endian).

Message: ``UINT16 tag id | UINT16 length (bytes after this field) | UINT8 type | payload``.
Read (type 0) payload: ``UINT16 len, name``; write (type 1): ``UINT16 len, name, UINT16 len, value``.
Reply: same header, ``UINT16 len, value``, then ``UINT16 error code (1 = success) | UINT8 ok``.
The server has no authentication or allow-list: every safety rule lives in the caller (``export.push``).
Unlike some clients it reads replies until complete (they may arrive fragmented), times out, checks the
tag id of every reply and reports connection errors instead of swallowing them.
"""

from __future__ import annotations

import socket
import struct

from ..errors import DeviceError

READ, WRITE = 0, 1


def encode_request(tag: int, kind: int, name: str, value: str | None = None) -> bytes:
    n = name.encode("ascii")
    body = struct.pack(">B", kind) + struct.pack(">H", len(n)) + n
    if kind == WRITE:
        v = (value or "").encode("ascii")
        body += struct.pack(">H", len(v)) + v
    return struct.pack(">HH", tag, len(body)) + body


def decode_reply(message: bytes) -> tuple[int, int, str, int, bool]:
    """(tag, type, value, error code, ok) of one complete reply message."""
    if len(message) < 4 + 1 + 2 + 3:
        raise DeviceError(f"controller reply too short ({len(message)} bytes)")
    tag, length = struct.unpack(">HH", message[:4])
    kind = message[4]
    vlen = struct.unpack(">H", message[5:7])[0]
    if 7 + vlen + 3 != len(message) or length != len(message) - 4:
        raise DeviceError("controller reply is malformed (lengths do not add up)")
    value = message[7:7 + vlen].decode("ascii", errors="replace")
    err, ok = struct.unpack(">HB", message[7 + vlen:])
    return tag, kind, value, err, bool(ok)


class C3BridgeClient:
    """One TCP connection to a KukaVarProxy / C3 Bridge server. Use as a context manager."""

    def __init__(self, host: str, port: int = 7000, timeout_s: float = 3.0) -> None:
        self.host, self.port, self.timeout_s = host, port, timeout_s
        self._sock: socket.socket | None = None
        self._tag = 0

    def __enter__(self) -> C3BridgeClient:
        try:
            self._sock = socket.create_connection((self.host, self.port), timeout=self.timeout_s)
        except OSError as exc:
            raise DeviceError(f"cannot connect to the robot controller at {self.host}:{self.port} "
                              f"({exc.strerror or exc}) — is KukaVarProxy/C3 Bridge running?") from None
        self._sock.settimeout(self.timeout_s)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._sock is not None:
            self._sock.close()
            self._sock = None

    def _recv_exactly(self, n: int) -> bytes:
        assert self._sock is not None
        buf = b""
        while len(buf) < n:
            try:
                chunk = self._sock.recv(n - len(buf))
            except TimeoutError:
                raise DeviceError(f"robot controller {self.host}:{self.port} did not answer within "
                                  f"{self.timeout_s:g} s") from None
            except OSError as exc:
                raise DeviceError(f"connection to the robot controller failed ({exc})") from None
            if not chunk:
                raise DeviceError("robot controller closed the connection mid-reply")
            buf += chunk
        return buf

    def _call(self, kind: int, name: str, value: str | None = None) -> str:
        if self._sock is None:
            raise DeviceError("not connected to the robot controller")
        self._tag = (self._tag + 1) % 0xFFFF or 1
        try:
            self._sock.sendall(encode_request(self._tag, kind, name, value))
        except OSError as exc:
            raise DeviceError(f"cannot send to the robot controller ({exc})") from None
        header = self._recv_exactly(4)
        length = struct.unpack(">H", header[2:4])[0]
        tag, rkind, val, err, ok = decode_reply(header + self._recv_exactly(length))
        if tag != self._tag:
            raise DeviceError(f"controller answered tag {tag}, expected {self._tag} — reply belongs to another "
                              "request; refusing to trust it")
        if rkind != kind or err != 1 or not ok:
            what = "read" if kind == READ else "write"
            raise DeviceError(f"controller refused to {what} {name} (error code {err})")
        return val

    def read(self, name: str) -> str:
        return self._call(READ, name)

    def write(self, name: str, value: str) -> str:
        return self._call(WRITE, name, value)
