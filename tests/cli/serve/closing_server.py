#!/usr/bin/python3
"""An HTTP/1.1 server for eq-serve's keep-alive race: a plain socket server (no framework, so
the moment it closes a connection is exact) that answers POST /act with a fixed 7-D action in
json-numpy, as the OpenVLA servers do, and then misbehaves on purpose:

  race   on every connection, answers the first request, keeps the connection alive, and
         closes it after reading the second request, without answering: what a server that
         closes an idle connection in the instant a client reuses it looks like to the client;
  drop   closes every connection after reading its first request, without answering.

Usage: closing_server.py race|drop PORTFILE COUNTFILE
Writes its port into PORTFILE, and after each request "CONNECTIONS REQUESTS ANSWERED" into
COUNTFILE.
"""
import os
import socket
import sys
import threading

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import jsonnp  # noqa: E402

mode, port_file, count_file = sys.argv[1], sys.argv[2], sys.argv[3]
counts = {"connections": 0, "requests": 0, "answered": 0}
lock = threading.Lock()
action = jsonnp.dumps(np.array([0.1, 0.2, 0.0, 0.0, 0.0, 0.3, 1.0], dtype=np.float32)).encode()


def count(key):
    with lock:
        counts[key] += 1
        text = "%d %d %d\n" % (counts["connections"], counts["requests"], counts["answered"])
        with open(count_file + ".tmp", "w") as f:
            f.write(text)
        os.rename(count_file + ".tmp", count_file)


def read_request(conn, buffer):
    """Reads one request (headers and a Content-Length body); returns the rest, or None at EOF."""
    while b"\r\n\r\n" not in buffer:
        chunk = conn.recv(65536)
        if not chunk:
            return None
        buffer += chunk
    head, _, rest = buffer.partition(b"\r\n\r\n")
    length = 0
    for line in head.split(b"\r\n")[1:]:
        name, _, value = line.partition(b":")
        if name.strip().lower() == b"content-length":
            length = int(value.strip())
    while len(rest) < length:
        chunk = conn.recv(65536)
        if not chunk:
            return None
        rest += chunk
    return rest[length:]


def serve(conn):
    count("connections")
    buffer = b""
    served = 0
    try:
        while True:
            buffer = read_request(conn, buffer)
            if buffer is None:
                return
            count("requests")
            served += 1
            if (mode == "drop") or (mode == "race" and served == 2):
                return
            conn.sendall(b"HTTP/1.1 200 OK\r\nContent-Type: application/json\r\n"
                         b"Content-Length: %d\r\n\r\n" % len(action) + action)
            count("answered")
    finally:
        conn.close()


sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
sock.bind(("127.0.0.1", 0))
sock.listen(16)
with open(port_file + ".tmp", "w") as f:
    f.write(str(sock.getsockname()[1]))
os.rename(port_file + ".tmp", port_file)
while True:
    client, _ = sock.accept()
    client.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    threading.Thread(target=serve, args=(client,), daemon=True).start()
