"""The stand-ins' listening socket: 127.0.0.1, the port given or one the system chooses, with
SO_REUSEADDR, and TCP_NODELAY, which the sockets it accepts inherit (without it an answer
written as a header and a body waited about 40 ms for the client's delayed ACK: measured, 45 ms
a request of bench/serve.sh, 2.5 ms with it). It listens before its port is published in
PORT_FILE (written under a temporary name, then renamed), so a client that connects at once
waits in the backlog until the server accepts."""
import os
import socket


def listening_socket(port_file, port=0):
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    sock.bind(("127.0.0.1", port))
    sock.listen(128)
    with open(port_file + ".tmp", "w") as f:
        f.write(str(sock.getsockname()[1]))
    os.rename(port_file + ".tmp", port_file)
    return sock
