"""A small KukaVarProxy / C3 Bridge server on 127.0.0.1 for the tests: real sockets, real bytes.

Behaviours: "normal", "fragment" (replies sent a few bytes at a time), "wrong_tag" (replies carry another
tag id), "silent" (reads the request, never answers), "drift" (reads back a different value after a write).
"""

from __future__ import annotations

import socket
import struct
import threading
import time


class KvpEmulator:
    def __init__(self, behaviour: str = "normal", variables: dict[str, str] | None = None) -> None:
        self.behaviour = behaviour
        self.vars = dict(variables or {})
        self.writes: list[tuple[str, str]] = []
        self._srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self._srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self._srv.bind(("127.0.0.1", 0))
        self._srv.listen(4)
        self._srv.settimeout(5.0)
        self.port = self._srv.getsockname()[1]
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, daemon=True)

    def __enter__(self) -> KvpEmulator:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._srv.close()
        self._thread.join(timeout=5)

    def _serve(self) -> None:
        try:
            conn, _ = self._srv.accept()
        except OSError:
            return
        with conn:
            conn.settimeout(5.0)
            while not self._stop.is_set():
                try:
                    header = self._recv(conn, 4)
                except (OSError, ConnectionError):
                    return
                tag, length = struct.unpack(">HH", header)
                body = self._recv(conn, length)
                kind = body[0]
                nlen = struct.unpack(">H", body[1:3])[0]
                name = body[3:3 + nlen].decode()
                if kind == 1:
                    vlen = struct.unpack(">H", body[3 + nlen:5 + nlen])[0]
                    value = body[5 + nlen:5 + nlen + vlen].decode()
                    self.vars[name] = value
                    self.writes.append((name, value))
                else:
                    value = self.vars.get(name, "")
                    if self.behaviour == "drift" and self.writes:
                        value = value.replace("X ", "X 1", 1)  # e.g. X 1856.6 -> X 11856.6
                if self.behaviour == "silent":
                    time.sleep(10)
                    return
                reply_tag = (tag + 7) % 0xFFFF if self.behaviour == "wrong_tag" else tag
                v = value.encode()
                payload = struct.pack(">B", kind) + struct.pack(">H", len(v)) + v + struct.pack(">HB", 1, 1)
                msg = struct.pack(">HH", reply_tag, len(payload)) + payload
                if self.behaviour == "fragment":
                    for i in range(0, len(msg), 3):
                        conn.sendall(msg[i:i + 3])
                        time.sleep(0.002)
                else:
                    conn.sendall(msg)

    @staticmethod
    def _recv(conn: socket.socket, n: int) -> bytes:
        buf = b""
        while len(buf) < n:
            chunk = conn.recv(n - len(buf))
            if not chunk:
                raise ConnectionError("client closed")
            buf += chunk
        return buf
