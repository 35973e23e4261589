"""``wcs push`` against a protocol emulator on 127.0.0.1 (real sockets)."""

import pytest

from timber_wcs.capture.c3bridge import C3BridgeClient, decode_reply, encode_request
from timber_wcs.errors import ConfigError, DeviceError, FitError
from timber_wcs.export.params import read_output_parameters
from timber_wcs.export.push import parse_frame, push_base, writable_variable

from .kvp_emulator import KvpEmulator

OLD = "{FRAME: X 0.0,Y 0.0,Z 0.0,A 0.0,B 0.0,C 0.0}"


def test_encoding_matches_the_protocol_example():
    assert encode_request(0x0100, 1, "$OV_PRO", "35") == bytes.fromhex("0100000e010007") + b"$OV_PRO" + b"\x00\x0235"
    tag, kind, value, err, ok = decode_reply(bytes.fromhex("01000008010002") + b"35" + bytes.fromhex("000101"))
    assert (tag, kind, value, err, ok) == (0x0100, 1, "35", 1, True)


@pytest.mark.parametrize("behaviour", ["normal", "fragment"])
def test_push_writes_reads_back_and_logs_old_value(result_file, behaviour):
    base = read_output_parameters(result_file)
    logs = []
    with KvpEmulator(behaviour, {"BASE_DATA[5]": OLD}) as kvp:
        rep = push_base(base, "127.0.0.1", 5, [5], port=kvp.port, log=logs.append)
    assert kvp.writes == [("BASE_DATA[5]", kvp.vars["BASE_DATA[5]"])]
    assert rep.old == (0.0,) * 6 and max(abs(a - b) for a, b in zip(rep.read_back, base.xyzabc, strict=True)) < 0.001
    assert "before" in logs[0] and "X 0.0" in logs[0] and "after" in logs[1]


def test_refusals_write_nothing(result_file):
    base = read_output_parameters(result_file)
    with KvpEmulator("normal", {"BASE_DATA[5]": OLD}) as kvp:
        with pytest.raises(ConfigError, match="not in allowed_base_indices"):
            push_base(base, "127.0.0.1", 5, [6], port=kvp.port)
        refused = type(base)(**{**base.__dict__, "verdict": "refused"})
        with pytest.raises(FitError, match="not sending"):
            push_base(refused, "127.0.0.1", 5, [5], port=kvp.port)
    assert kvp.writes == []
    with pytest.raises(ConfigError, match="never \\$BASE"):
        writable_variable("$BASE", [5])


def test_wrong_tag_id_is_not_trusted(result_file):
    base = read_output_parameters(result_file)
    with KvpEmulator("wrong_tag", {"BASE_DATA[5]": OLD}) as kvp, pytest.raises(DeviceError, match="tag"):
        push_base(base, "127.0.0.1", 5, [5], port=kvp.port)
    assert kvp.writes == []  # it stopped at the first (read) reply


def test_read_back_mismatch_is_an_error(result_file):
    base = read_output_parameters(result_file)
    with KvpEmulator("drift", {"BASE_DATA[5]": OLD}) as kvp, pytest.raises(DeviceError, match="read back"):
        push_base(base, "127.0.0.1", 5, [5], port=kvp.port)


def test_timeout_and_unreachable():
    with (KvpEmulator("silent") as kvp, C3BridgeClient("127.0.0.1", kvp.port, timeout_s=0.3) as c,
          pytest.raises(DeviceError, match="did not answer within 0.3 s")):
        c.read("$OV_PRO")
    with pytest.raises(DeviceError, match="cannot connect"), C3BridgeClient("127.0.0.1", 1, timeout_s=0.5):
        pass


def test_parse_frame():
    assert parse_frame("{FRAME: X 1.5,Y -2,Z 3e2,A 0.1,B -0.2,C 179.9}") == (1.5, -2.0, 300.0, 0.1, -0.2, 179.9)
    with pytest.raises(DeviceError):
        parse_frame("garbage")


def test_push_cli_needs_allowed_index(result_file, tmp_path, capsys):
    from timber_wcs.cli.main import main

    cfg = tmp_path / "robot.yaml"
    cfg.write_text("controller:\n  host: 127.0.0.1\n  allowed_base_indices: []\n")
    code = main(["push", "--params", str(result_file), "--base-index", "5", "--robot-config", str(cfg)])
    assert code == 2 and "allowed_base_indices" in capsys.readouterr().err
    with KvpEmulator("normal", {"BASE_DATA[5]": OLD}) as kvp:
        cfg.write_text(f"controller:\n  host: 127.0.0.1\n  port: {kvp.port}\n  allowed_base_indices: [5]\n")
        code = main(["push", "--params", str(result_file), "--base-index", "5", "--robot-config", str(cfg)])
    assert code == 0 and kvp.writes
