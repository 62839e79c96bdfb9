"""An independent reader of binary PGM files, to check the map loader against."""


def parse_pgm(data: bytes) -> tuple[int, int, int, bytes]:
    """(width, height, maxval, pixels) of a binary PGM, comment lines allowed."""
    tokens: list[bytes] = []
    i = 0
    while len(tokens) < 4:
        if data[i : i + 1] == b"#":
            i = data.index(b"\n", i) + 1
        elif data[i : i + 1].isspace():
            i += 1
        else:
            j = i
            while not data[j : j + 1].isspace():
                j += 1
            tokens.append(data[i:j])
            i = j
    assert tokens[0] == b"P5"
    return int(tokens[1]), int(tokens[2]), int(tokens[3]), data[i + 1 :]
