//! `rigsim certs`: the room's certificate authority and its certificates (issue 21 §2), with
//! rcgen. The edge router trusts only this CA for clients (mutual TLS), and the CA's key never
//! needs to leave the PC that issues certificates.
//!
//! ```sh
//! rigsim certs ca --out certs                                  # certs/ca.pem, certs/ca.key
//! rigsim certs issue edge --ca certs --san 10.78.0.1 --out certs                 # the edge router
//! rigsim certs issue alice --ca certs --client-config tls/10.78.0.1:7447 --out alice/   # an engineer
//! ```

use anyhow::{bail, Context, Result};
use rcgen::{
    BasicConstraints, CertificateParams, DnType, ExtendedKeyUsagePurpose, IsCa, Issuer, KeyPair,
    KeyUsagePurpose,
};
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Subcommand)]
pub enum CertsCommand {
    /// Make the room's CA: DIR/ca.pem (give it to every host and engineer) and DIR/ca.key
    /// (keep it on the PC that issues certificates).
    Ca {
        #[arg(long)]
        out: PathBuf,
        /// The CA's name (its certificate's common name).
        #[arg(long, default_value = "rigsim room CA")]
        name: String,
        /// Validity [days].
        #[arg(long, default_value_t = 3650)]
        days: u32,
    },
    /// Issue a certificate signed by the room's CA for a host or an engineer: DIR/NAME.pem,
    /// DIR/NAME.key and a copy of ca.pem; with --client-config, DIR/NAME.json5, a zenoh client
    /// configuration that connects to the edge with it (`rigsim tap --zenoh-config NAME.json5`).
    Issue {
        /// Common name: the host's or engineer's name (access control matches it).
        name: String,
        /// Directory of the CA (ca.pem, ca.key).
        #[arg(long)]
        ca: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// Addresses or DNS names the certificate is valid for (a server: the addresses
        /// clients dial), comma separated.
        #[arg(long, value_delimiter = ',')]
        san: Vec<String>,
        /// Validity [days].
        #[arg(long, default_value_t = 365)]
        days: u32,
        /// Write NAME.json5: a zenoh client that connects to this edge endpoint (`tls/ADDR:PORT`).
        #[arg(long)]
        client_config: Option<String>,
    },
}

pub fn run(c: CertsCommand) -> Result<()> {
    match c {
        CertsCommand::Ca { out, name, days } => make_ca(&out, &name, days),
        CertsCommand::Issue {
            name,
            ca,
            out,
            san,
            days,
            client_config,
        } => issue(&name, &ca, &out, &san, days, client_config.as_deref()),
    }
}

fn validity(p: &mut CertificateParams, days: u32) -> Result<()> {
    let now = time::OffsetDateTime::now_utc();
    p.not_before = now - time::Duration::hours(1);
    p.not_after = now + time::Duration::days(i64::from(days.max(1)));
    Ok(())
}

/// Writes `files` (name, contents) into `dir`, refusing to overwrite any: a new CA over an
/// old one would silently lock out every certificate it signed.
fn write_new(dir: &Path, files: &[(String, String)]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    for (name, _) in files {
        let p = dir.join(name);
        if p.exists() {
            bail!(
                "{} exists already; remove it first to replace it",
                p.display()
            );
        }
    }
    for (name, body) in files {
        let p = dir.join(name);
        let tmp = dir.join(format!("{name}.tmp"));
        std::fs::write(&tmp, body).with_context(|| format!("writing {}", tmp.display()))?;
        if name.ends_with(".key") {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&tmp, std::fs::Permissions::from_mode(0o600))?;
        }
        std::fs::rename(&tmp, &p).with_context(|| format!("writing {}", p.display()))?;
        println!("wrote {}", p.display());
    }
    Ok(())
}

pub fn make_ca(out: &Path, name: &str, days: u32) -> Result<()> {
    let mut p = CertificateParams::new(Vec::<String>::new())?;
    p.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
    p.distinguished_name.push(DnType::CommonName, name);
    p.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
    validity(&mut p, days)?;
    let key = KeyPair::generate()?;
    let cert = p.self_signed(&key)?;
    write_new(
        out,
        &[
            ("ca.pem".into(), cert.pem()),
            ("ca.key".into(), key.serialize_pem()),
        ],
    )
}

pub fn issue(
    name: &str,
    ca_dir: &Path,
    out: &Path,
    san: &[String],
    days: u32,
    client_config: Option<&str>,
) -> Result<()> {
    rigsim_schemas::topics::validate_name("certificate name", name)?;
    let read = |f: &str| {
        std::fs::read_to_string(ca_dir.join(f)).with_context(|| {
            format!(
                "reading {} (rigsim certs ca makes it)",
                ca_dir.join(f).display()
            )
        })
    };
    let (ca_pem, ca_key) = (read("ca.pem")?, read("ca.key")?);
    let ca_key = KeyPair::from_pem(&ca_key).context("ca.key: not a PEM private key")?;
    let issuer =
        Issuer::from_ca_cert_pem(&ca_pem, ca_key).context("ca.pem: not a CA certificate")?;
    let mut names = vec![name.to_string()];
    names.extend(san.iter().cloned());
    let mut p = CertificateParams::new(names)?;
    p.distinguished_name.push(DnType::CommonName, name);
    p.use_authority_key_identifier_extension = true;
    p.key_usages = vec![
        KeyUsagePurpose::DigitalSignature,
        KeyUsagePurpose::KeyEncipherment,
    ];
    p.extended_key_usages = vec![
        ExtendedKeyUsagePurpose::ServerAuth,
        ExtendedKeyUsagePurpose::ClientAuth,
    ];
    validity(&mut p, days)?;
    let key = KeyPair::generate()?;
    let cert = p.signed_by(&key, &issuer)?;
    let mut files = vec![
        (format!("{name}.pem"), cert.pem()),
        (format!("{name}.key"), key.serialize_pem()),
    ];
    match std::fs::read_to_string(out.join("ca.pem")) {
        Ok(existing) if existing == ca_pem => {}
        Ok(_) => bail!(
            "{} is another CA's certificate; issue into another directory",
            out.join("ca.pem").display()
        ),
        Err(_) => files.push(("ca.pem".into(), ca_pem.clone())),
    }
    if let Some(edge) = client_config {
        rigsim_bus::check_room_endpoint(edge)?;
        if !edge.starts_with("tls/") {
            bail!("--client-config {edge}: the edge is reached over TLS (tls/ADDR:PORT)");
        }
        std::fs::create_dir_all(out)?;
        let abs = std::fs::canonicalize(out)?;
        files.push((format!("{name}.json5"), client_json5(edge, &abs, name)));
    }
    write_new(out, &files)
}

/// A zenoh client configuration for engineer `name` whose files are in `dir`.
pub fn client_json5(edge: &str, dir: &Path, name: &str) -> String {
    let p = |f: &str| serde_json::to_string(&dir.join(f).display().to_string()).unwrap_or_default();
    format!(
        "// Written by `rigsim certs issue {name}`: a zenoh client that reaches the rig only\n\
         // through the room's edge router, over TLS with this certificate.\n\
         // Use: rigsim tap --zenoh-config {name}.json5 --rig <rig>\n\
         {{\n  mode: \"client\",\n  connect: {{ endpoints: [\"{edge}\"] }},\n  \
         scouting: {{ multicast: {{ enabled: false }}, gossip: {{ enabled: false }} }},\n  \
         transport: {{ link: {{ tls: {{\n    enable_mtls: true,\n    root_ca_certificate: {},\n    \
         connect_certificate: {},\n    connect_private_key: {},\n  }} }} }},\n}}\n",
        p("ca.pem"),
        p(&format!("{name}.pem")),
        p(&format!("{name}.key")),
    )
}
