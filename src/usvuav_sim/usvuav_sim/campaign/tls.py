"""The cluster's TLS folder, and which schedulers a campaign connects to.

A Dask scheduler runs whatever Python a client sends it, on every worker: whoever reaches its port
can run code as the user on every host. So a campaign on another host's scheduler goes over mutual
TLS (``tls://``; Dask's ``distributed.security.Security``): the scheduler, the workers and the
client each hold the same folder, ``ca.pem`` (the cluster's CA), ``cert.pem`` and ``key.pem`` (the
one certificate of the cluster, signed by that CA), and each side refuses a peer whose certificate
that CA did not sign. ``usvuav-tls new DIR`` makes the folder (:func:`make_tls_dir`); the CA's own
key is not kept, so nothing outside the folder can sign another certificate the cluster trusts.

:func:`check_scheduler` is the rule of ``campaign.sh --scheduler``: ``tls://`` needs ``--tls-dir``;
``tcp://`` only to this host's loopback, or anywhere with ``--insecure``.
"""

from __future__ import annotations

import argparse
import datetime
import ipaddress
import os
import stat
import sys
from pathlib import Path

from usvuav_msgs_py.params import ConfigError

FILES = {"ca": "ca.pem", "cert": "cert.pem", "key": "key.pem"}  # the folder's three files
DAYS = 365  # a new folder's validity (usvuav-tls new --days)


def _is_loopback(host: str) -> bool:
    """``localhost`` or a loopback address literal (no name lookup: a name could resolve anywhere)."""
    if host.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def split_address(address: str) -> tuple[str, str]:
    """(scheme, host) of a scheduler address: ``tls://alpha:8786`` -> ("tls", "alpha"); Dask's
    default scheme, tcp, where none is given."""
    scheme, _, rest = address.rpartition("://")
    scheme = scheme or "tcp"
    hostport = rest.split("/", 1)[0]
    if hostport.startswith("["):  # [::1]:8786
        host = hostport[1:].split("]", 1)[0]
    else:
        host = hostport.rsplit(":", 1)[0] if hostport.count(":") == 1 else hostport
    return scheme, host


def check_scheduler(address: str, tls_dir: Path | None, insecure: bool) -> None:
    """Refuse, with one line, a scheduler a campaign must not connect to as asked (ConfigError):
    ``tls://`` without a TLS folder, a TLS folder for a plain address, a scheme other than tls and
    tcp, and ``tcp://`` to another host without ``--insecure``."""
    scheme, host = split_address(address)
    if not host:
        raise ConfigError(f"--scheduler {address}: no host in it (e.g. tls://alpha:8786)")
    if ":" in host and "[" not in address:  # (split_address keeps an unbracketed IPv6 host:port whole)
        raise ConfigError(f"--scheduler {address}: an IPv6 address needs brackets (e.g. tls://[::1]:8786)")
    if scheme == "tls":
        if tls_dir is None:
            raise ConfigError(
                f"--scheduler {address}: give the cluster's TLS folder with --tls-dir DIR "
                f"(made by `usvuav-tls new DIR`)"
            )
        return
    if scheme != "tcp":
        raise ConfigError(f"--scheduler {address}: the scheme must be tls:// (or tcp:// on this host), not {scheme}://")
    if tls_dir is not None:
        raise ConfigError(f"--tls-dir {tls_dir}: the scheduler address must then be tls://, not {address}")
    if not _is_loopback(host) and not insecure:
        raise ConfigError(
            f"--scheduler {address}: refused: plain tcp:// lets anyone who reaches {host}'s port "
            f"run code on every worker; use tls://{address.rpartition('://')[2]} with --tls-dir DIR "
            f"(usvuav-tls new DIR), or say --insecure on a network only you reach"
        )


def security_of(tls_dir: Path, roles=("client",)):
    """The ``Security`` of ``roles`` (client, scheduler, worker) from the folder, its files checked
    first (ConfigError, one line): all three there, the key readable by its owner only, the
    certificate and key loadable. The client's alone for campaign.sh; :func:`cluster_security` for
    a cluster started from Python (dask-jobqueue's ``security=``)."""
    import ssl

    from distributed.security import Security

    tls_dir = Path(tls_dir).expanduser()
    if not tls_dir.is_dir():
        raise ConfigError(f"--tls-dir {tls_dir}: no such folder (make one with `usvuav-tls new {tls_dir}`)")
    paths = {k: tls_dir / f for k, f in FILES.items()}
    missing = [f.name for f in paths.values() if not f.is_file()]
    if missing:
        raise ConfigError(
            f"--tls-dir {tls_dir}: {', '.join(missing)} missing (a folder of `usvuav-tls new` "
            f"holds {', '.join(FILES.values())})"
        )
    mode = stat.S_IMODE(paths["key"].stat().st_mode)
    if mode & 0o077:
        raise ConfigError(
            f"--tls-dir {tls_dir}: key.pem is readable by others (mode {mode:04o}): chmod 600 {paths['key']}"
        )
    try:
        from cryptography import x509

        ends = x509.load_pem_x509_certificate(paths["cert"].read_bytes()).not_valid_after_utc
    except ValueError as e:
        raise ConfigError(f"--tls-dir {tls_dir}: cert.pem is not a certificate ({e})") from None
    if ends <= datetime.datetime.now(datetime.UTC):
        raise ConfigError(
            f"--tls-dir {tls_dir}: cert.pem expired on {ends:%Y-%m-%d}: make a new folder "
            f"(usvuav-tls new) and give it to every side"
        )
    files = {f"tls_{role}_{k}": str(paths[k]) for role in roles for k in ("cert", "key")}
    sec = Security(tls_ca_file=str(paths["ca"]), require_encryption=True, **files)
    try:
        for role in roles:
            sec.get_connection_args(role)  # builds the SSL context: loads the CA, the cert and its key
    except (ssl.SSLError, OSError, ValueError) as e:
        raise ConfigError(f"--tls-dir {tls_dir}: not a usable TLS folder ({e})") from None
    return sec


def cluster_security(tls_dir: str | os.PathLike):
    """The ``Security`` of every role (the scheduler, the workers, the client) from the folder: for
    ``SLURMCluster(security=..., protocol="tls://")`` (README, "Slurm"), whose workers' job scripts
    then name the folder's files (a folder on a disk the nodes share)."""
    return security_of(tls_dir, ("client", "scheduler", "worker"))


def make_tls_dir(folder: Path, hosts=(), days: int = DAYS, force: bool = False) -> dict:
    """Write a CA and one certificate (with its key) for the whole cluster into ``folder``: the
    folder 0700, every file 0600. EC P-256 keys; the certificate names localhost, 127.0.0.1 and
    ``hosts`` (Dask checks the CA's signature, not the name: any host holding the folder may serve),
    is good for server and client authentication, and lasts ``days``. Returns the files' paths."""
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise ConfigError(f"{folder}: not a folder")
    if folder.exists() and any(folder.iterdir()) and not force:
        raise ConfigError(f"{folder}: exists and is not empty (--force replaces its TLS files)")
    folder.mkdir(parents=True, exist_ok=True)
    folder.chmod(0o700)
    now = datetime.datetime.now(datetime.UTC)
    start, end = now - datetime.timedelta(minutes=5), now + datetime.timedelta(days=days)

    ca_key = ec.generate_private_key(ec.SECP256R1())
    ca_name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "usvuav cluster CA")])
    ca = (
        x509.CertificateBuilder()
        .subject_name(ca_name)
        .issuer_name(ca_name)
        .public_key(ca_key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(start)
        .not_valid_after(end)
        .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
        .add_extension(
            x509.KeyUsage(
                digital_signature=False,
                content_commitment=False,
                key_encipherment=False,
                data_encipherment=False,
                key_agreement=False,
                key_cert_sign=True,
                crl_sign=True,
                encipher_only=False,
                decipher_only=False,
            ),
            critical=True,
        )
        .add_extension(x509.SubjectKeyIdentifier.from_public_key(ca_key.public_key()), critical=False)
        .sign(ca_key, hashes.SHA256())
    )

    key = ec.generate_private_key(ec.SECP256R1())
    names = [x509.DNSName("localhost"), x509.IPAddress(ipaddress.ip_address("127.0.0.1"))]
    for h in hosts:
        try:
            names.append(x509.IPAddress(ipaddress.ip_address(h)))
        except ValueError:
            names.append(x509.DNSName(h))
    cert = (
        x509.CertificateBuilder()
        .subject_name(x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "usvuav cluster")]))
        .issuer_name(ca_name)
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(start)
        .not_valid_after(end)
        .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
        .add_extension(x509.SubjectAlternativeName(names), critical=False)
        .add_extension(
            x509.ExtendedKeyUsage([ExtendedKeyUsageOID.SERVER_AUTH, ExtendedKeyUsageOID.CLIENT_AUTH]), critical=False
        )
        .add_extension(x509.AuthorityKeyIdentifier.from_issuer_public_key(ca_key.public_key()), critical=False)
        .sign(ca_key, hashes.SHA256())
    )

    pem = serialization.Encoding.PEM
    contents = {
        "ca": ca.public_bytes(pem),
        "cert": cert.public_bytes(pem),
        "key": key.private_bytes(pem, serialization.PrivateFormat.PKCS8, serialization.NoEncryption()),
    }
    out = {}
    for k, data in contents.items():
        path = folder / FILES[k]
        path.unlink(missing_ok=True)
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)  # owner-only from its first byte
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        out[k] = path
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(
        prog="usvuav-tls",
        description="The TLS folder of a Dask cluster for campaigns "
        "on several hosts: a CA and one certificate, given to the scheduler, the workers "
        "and campaign.sh --tls-dir.",
    )
    sub = ap.add_subparsers(dest="verb", required=True)
    new = sub.add_parser("new", help="make a folder: ca.pem, cert.pem, key.pem (owner-only)")
    new.add_argument("folder", type=Path)
    new.add_argument(
        "--host",
        action="append",
        default=[],
        help="a host name or address the certificate names "
        "(repeatable; informative: Dask checks the CA's signature, not the name)",
    )
    new.add_argument("--days", type=int, default=DAYS, help=f"validity in days (default {DAYS})")
    new.add_argument("--force", action="store_true", help="replace the TLS files of a folder that has some")
    args = ap.parse_args(argv)
    if args.days < 1:
        ap.error("--days must be >= 1")
    try:
        files = make_tls_dir(args.folder, args.host, args.days, args.force)
    except (ConfigError, OSError, ValueError, OverflowError) as e:
        print(f"usvuav-tls: {e}", file=sys.stderr)
        sys.exit(2)
    print(
        f"usvuav-tls: wrote {', '.join(str(p) for p in files.values())} (valid {args.days} days, owner-only); "
        f"copy {args.folder} to every host of the cluster (scp -rp), and give it to the scheduler, the workers "
        f"and campaign.sh --tls-dir",
        file=sys.stderr,
    )


if __name__ == "__main__":
    main()
