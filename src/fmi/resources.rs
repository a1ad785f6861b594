//! Where the unit's resources are. FMI 2.0 gives the resources folder as a `file:` URI
//! (`fmuResourceLocation`), FMI 3.0 as a native path ending in a separator (`resourcePath`);
//! the instance keeps the URI form (an FMI 3.0 path becomes the URI that names it) and a
//! `maneuver` given by a relative name is read from the folder the URI names.
//!
//! Both conversions take the host's path convention as an argument ([`Host`]), so that the
//! Windows rules (drive letters, UNC shares, `\`) are tested on every platform; the library
//! uses [`Host::NATIVE`].

/// A platform's path convention.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Host {
    /// `/` is the root and the only separator.
    Unix,
    /// Drive letters (`C:\`), UNC shares (`\\server\share\`), `\` and `/` as separators.
    Windows,
}

impl Host {
    /// The convention of the platform this library was built for.
    pub const NATIVE: Host = if cfg!(windows) { Host::Windows } else { Host::Unix };
}

/// What a resource location must look like, for the messages that refuse one.
const EXPECTED: &str = "a file URI naming a local folder: file:///path/to/resources \
                        (file:///C:/path/to/resources on Windows; file:/path and \
                        file://localhost/path also work)";

/// The `file:` URI of an FMI 3.0 `resourcePath` (a native absolute path). `%` is escaped so
/// that [`folder`] gives the path back; anything that is not an absolute path stays as it is
/// (and [`folder`] refuses it, naming it, when a relative maneuver needs it).
pub fn uri_of_path(path: &str, host: Host) -> String {
    let escaped = |p: &str| p.replace('%', "%25");
    match host {
        Host::Unix if path.starts_with('/') => format!("file://{}", escaped(path)),
        Host::Windows => {
            let slashed = path.replace('\\', "/");
            if has_drive(&slashed) {
                format!("file:///{}", escaped(&slashed))
            } else if let Some(share) = slashed.strip_prefix("//") {
                // \\server\share\dir\ → file://server/share/dir/
                format!("file://{}", escaped(share))
            } else {
                path.to_string()
            }
        }
        Host::Unix => path.to_string(),
    }
}

/// The native folder a `file:` resource location names on `host`: `file:///tmp/r` is `/tmp/r`
/// on Unix, `file:///C:/r%20s` is `C:\r s` on Windows and `file://server/share/r` the UNC
/// path `\\server\share\r` there. `%XX` escapes are decoded. Refused, with a message naming
/// the location and the forms allowed: another scheme, a host other than `localhost` on Unix
/// (a remote folder cannot be opened there), a path that is not absolute, escapes that do
/// not decode to UTF-8.
pub fn folder(uri: &str, host: Host) -> Result<String, String> {
    let refuse = |why: &str| format!("the resource location {uri:?} {why}: it must be {EXPECTED}");
    if uri.is_empty() {
        return Err(format!("no resource location was given at instantiation: it would be {EXPECTED}"));
    }
    // the scheme is case-insensitive (RFC 3986 §3.1)
    let rest = match uri.get(..5) {
        Some(s) if s.eq_ignore_ascii_case("file:") => &uri[5..],
        _ => return Err(refuse("is not a file: URI")),
    };
    let path = match rest.strip_prefix("//") {
        Some(authority_and_path) => {
            let (authority, path) = match authority_and_path.find('/') {
                Some(i) => authority_and_path.split_at(i),
                None => (authority_and_path, ""),
            };
            if authority.is_empty() || authority.eq_ignore_ascii_case("localhost") {
                path.to_string()
            } else if host == Host::Windows && has_drive(authority) {
                // file://C:/dir, a common malformed spelling of file:///C:/dir
                format!("/{authority}{path}")
            } else if host == Host::Windows {
                // file://server/share/dir, a UNC path
                format!("//{authority}{path}")
            } else {
                return Err(refuse(&format!(
                    "names the host {authority:?}, whose folders cannot be opened here"
                )));
            }
        }
        None => rest.to_string(),
    };
    if !path.starts_with('/') {
        return Err(refuse("does not hold an absolute path"));
    }
    let path = percent_decode(&path).map_err(|why| refuse(&why))?;
    match host {
        Host::Unix => Ok(path),
        Host::Windows => {
            // /C:/dir → C:/dir (also the old /C|/dir); //server/share stays a UNC path
            let path = match path.strip_prefix('/') {
                Some(p)
                    if p.len() >= 2
                        && p.as_bytes()[0].is_ascii_alphabetic()
                        && matches!(p.as_bytes()[1], b':' | b'|') =>
                {
                    format!("{}:{}", &p[..1], &p[2..])
                }
                _ => path,
            };
            Ok(path.replace('/', "\\"))
        }
    }
}

/// Whether `p` starts with a drive letter and a colon (`C:`), as a Windows path does.
fn has_drive(p: &str) -> bool {
    let b = p.as_bytes();
    b.len() >= 2 && b[0].is_ascii_alphabetic() && b[1] == b':'
}

/// Decodes `%XX` escapes of a URI path (a space is `%20`); a `%` not followed by two hex
/// digits stands for itself (importers that do not escape `%` write it so).
fn percent_decode(s: &str) -> Result<String, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8(out).map_err(|_| "has %-escapes that do not decode to UTF-8 text".to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use Host::{Unix, Windows};

    #[test]
    fn unix_file_uris_name_their_folder() {
        assert_eq!(folder("file:///tmp/x/resources", Unix).unwrap(), "/tmp/x/resources");
        assert_eq!(folder("file:///tmp/x/resources/", Unix).unwrap(), "/tmp/x/resources/");
        assert_eq!(folder("file:/tmp/r", Unix).unwrap(), "/tmp/r");
        assert_eq!(folder("file://localhost/tmp/r", Unix).unwrap(), "/tmp/r");
        assert_eq!(folder("FILE://LocalHost/tmp/r", Unix).unwrap(), "/tmp/r");
        assert_eq!(folder("file:///tmp/my%20dir/100%25/r", Unix).unwrap(), "/tmp/my dir/100%/r");
        assert_eq!(folder("file:///tmp/caf%C3%A9", Unix).unwrap(), "/tmp/café");
        // an unescaped % stands for itself
        assert_eq!(folder("file:///tmp/100%/r", Unix).unwrap(), "/tmp/100%/r");
        // a Windows URI on Unix is the absolute path it spells
        assert_eq!(folder("file:///C:/r", Unix).unwrap(), "/C:/r");
    }

    #[test]
    fn windows_file_uris_name_drive_and_unc_folders() {
        assert_eq!(folder("file:///C:/Users/me/resources", Windows).unwrap(), r"C:\Users\me\resources");
        assert_eq!(folder("file:///C:/Users/me/resources/", Windows).unwrap(), r"C:\Users\me\resources\");
        assert_eq!(folder("file:/C:/r", Windows).unwrap(), r"C:\r");
        assert_eq!(folder("file://localhost/C:/r", Windows).unwrap(), r"C:\r");
        assert_eq!(folder("file://C:/r", Windows).unwrap(), r"C:\r");
        assert_eq!(folder("file:///c|/r", Windows).unwrap(), r"c:\r");
        assert_eq!(
            folder("file:///Z:/my%20units/100%25/resources", Windows).unwrap(),
            r"Z:\my units\100%\resources"
        );
        assert_eq!(folder("file:///C%3A/r", Windows).unwrap(), r"C:\r");
        assert_eq!(
            folder("file://server/share/units/resources", Windows).unwrap(),
            r"\\server\share\units\resources"
        );
        assert_eq!(folder("file:////server/share/r", Windows).unwrap(), r"\\server\share\r");
        // root of the current drive
        assert_eq!(folder("file:///r", Windows).unwrap(), r"\r");
    }

    #[test]
    fn locations_that_name_no_local_folder_are_refused_with_the_forms_allowed() {
        for (uri, host, why) in [
            ("", Unix, "no resource location"),
            ("http://example.com/r", Unix, "not a file: URI"),
            ("/tmp/r", Unix, "not a file: URI"),
            ("C:\\r", Windows, "not a file: URI"),
            ("file://server/share/r", Unix, "names the host \"server\""),
            ("file:relative/r", Unix, "not hold an absolute path"),
            ("file:///tmp/%FF", Unix, "UTF-8"),
        ] {
            let e = folder(uri, host).unwrap_err();
            assert!(e.contains(why) && e.contains("file:///path/to/resources"), "{uri}: {e}");
            if !uri.is_empty() {
                assert!(e.contains(&format!("{uri:?}")), "{uri}: {e}");
            }
        }
    }

    #[test]
    fn an_fmi3_resource_path_becomes_the_uri_that_names_it_again() {
        for (path, host, uri) in [
            ("/tmp/x/resources/", Unix, "file:///tmp/x/resources/"),
            ("/tmp/100%20 x/resources/", Unix, "file:///tmp/100%2520 x/resources/"),
            (r"C:\Users\me\crane\resources\", Windows, "file:///C:/Users/me/crane/resources/"),
            (r"Z:\tmp\100% x\resources\", Windows, "file:///Z:/tmp/100%25 x/resources/"),
            ("C:/mixed\\sep/", Windows, "file:///C:/mixed/sep/"),
            (r"\\server\share\resources\", Windows, "file://server/share/resources/"),
        ] {
            assert_eq!(uri_of_path(path, host), uri);
            let back = folder(uri, host).unwrap();
            let native = if host == Windows { path.replace('/', "\\") } else { path.to_string() };
            assert_eq!(back, native, "{path}");
        }
        // not an absolute path: kept, and refused by folder() when it is needed
        assert_eq!(uri_of_path("", Unix), "");
        assert_eq!(uri_of_path("resources/", Unix), "resources/");
        assert_eq!(uri_of_path(r"resources\", Windows), r"resources\");
        assert!(folder(&uri_of_path("resources/", Unix), Unix).is_err());
    }
}
