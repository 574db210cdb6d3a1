//! The roles an account may hold (docs/security.md): an operator works at a station, an
//! engineer edits jobs, cells, costs and levels, a supervisor reviews, overrides and
//! aborts, an admin manages accounts, stations and robots and may do everything. A person
//! may hold several.

use std::fmt;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Role {
    Operator,
    Engineer,
    Supervisor,
    Admin,
}

impl Role {
    pub const ALL: [Role; 4] = [
        Role::Operator,
        Role::Engineer,
        Role::Supervisor,
        Role::Admin,
    ];

    /// The role's name as stored, typed on the command line and shown.
    pub fn name(self) -> &'static str {
        match self {
            Role::Operator => "operator",
            Role::Engineer => "engineer",
            Role::Supervisor => "supervisor",
            Role::Admin => "admin",
        }
    }

    /// The role a name names, or a message naming the roles there are.
    pub fn parse(text: &str) -> Result<Role, String> {
        let text = text.trim();
        Role::ALL
            .into_iter()
            .find(|r| r.name().eq_ignore_ascii_case(text))
            .ok_or_else(|| {
                format!(
                    "'{text}' is not a role; the roles are operator, engineer, supervisor and admin"
                )
            })
    }
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The roles one account holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct Roles(u8);

impl Roles {
    pub fn of(roles: impl IntoIterator<Item = Role>) -> Roles {
        Roles(roles.into_iter().fold(0, |bits, r| bits | Roles::bit(r)))
    }

    /// The roles of a stored list ("engineer,supervisor"); unknown names are skipped, as
    /// the table's CHECK lets none in.
    pub fn from_list(list: &str) -> Roles {
        Roles::of(list.split(',').filter_map(|r| Role::parse(r).ok()))
    }

    fn bit(role: Role) -> u8 {
        1 << (role as u8)
    }

    /// Whether the account holds the role.
    pub fn holds(self, role: Role) -> bool {
        self.0 & Roles::bit(role) != 0
    }

    /// Whether the account may do what `role` may: it holds the role, or is an admin.
    pub fn allow(self, role: Role) -> bool {
        self.holds(role) || self.holds(Role::Admin)
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    pub fn iter(self) -> impl Iterator<Item = Role> {
        Role::ALL.into_iter().filter(move |r| self.holds(*r))
    }

    /// "engineer, supervisor".
    pub fn names(self) -> String {
        self.iter().map(Role::name).collect::<Vec<_>>().join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_role_is_parsed_by_name_in_any_case_and_an_unknown_one_is_refused_by_name() {
        assert_eq!(Role::parse("Engineer"), Ok(Role::Engineer));
        assert_eq!(Role::parse(" admin "), Ok(Role::Admin));
        let err = Role::parse("boss").unwrap_err();
        assert!(err.contains("'boss' is not a role"), "{err}");
        assert!(err.contains("supervisor"), "{err}");
    }

    #[test]
    fn an_admin_is_allowed_what_every_role_is_and_others_only_their_own() {
        let admin = Roles::of([Role::Admin]);
        assert!(Role::ALL.into_iter().all(|r| admin.allow(r)));
        let engineer = Roles::of([Role::Engineer]);
        assert!(engineer.allow(Role::Engineer));
        assert!(!engineer.allow(Role::Supervisor));
        assert!(!engineer.allow(Role::Admin));
    }

    #[test]
    fn a_stored_role_list_reads_back_as_the_same_roles() {
        let roles = Roles::of([Role::Supervisor, Role::Engineer]);
        assert_eq!(roles.names(), "engineer, supervisor");
        assert_eq!(Roles::from_list("engineer,supervisor"), roles);
        assert!(Roles::from_list("").is_empty());
    }
}
