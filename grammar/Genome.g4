// The genome language (../shared/spec/genome-language.md §2-§4).
// Only compiler/parse sees the generated parser; it builds our own AST.
grammar Genome;

file        : item* EOF ;

item        : importDecl | paramDecl | proteinDecl | tissueDecl | stateDecl
            | fieldDecl | geneDecl | moduleDecl | useDecl | worldDecl | embryoDecl ;

importDecl  : IMPORT (qualName | STRING) (AS ID)? ';' ;
// `param p = 0.2 in [0, 1];` parses as an `in` expression; the AST builder splits it.
paramDecl   : PARAM ID '=' expr ';' ;
proteinDecl : PROTEIN ID '{' setting* '}' ;
setting     : ID '=' expr ';' ;
tissueDecl  : TISSUE ID (',' ID)* ';' ;
stateDecl   : STATE ID '=' expr ';' ;
fieldDecl   : FIELD ID '=' expr ';' ;
geneDecl    : GENE ID '{' geneStmt* '}' ;
moduleDecl  : MODULE ID '(' (moduleParam (',' moduleParam)*)? ')' '{' item* '}' ;
moduleParam : ID ':' paramKind ('=' expr)?   # typedParam
            | ID '=' expr               # defaultParam
            ;
paramKind   : PROTEIN | TISSUE | ID ;
useDecl     : USE qualName '(' (arg (',' arg)*)? ')' AS ID ';' ;
arg         : (ID '=')? expr ;
worldDecl   : WORLD '{' setting* '}' ;
embryoDecl  : EMBRYO '{' embryoStmt* '}' ;

geneStmt    : WHEN expr ';'                                   # whenStmt
            | ACTIVITY expr ';'                               # activityStmt
            | action ';'                                      # actionStmt
            ;
action      : PRODUCE qualName expr                           # produceAction
            | CONSUME qualName expr                           # consumeAction
            | GROW expr                                       # growAction
            | DIVIDE direction?                               # divideAction
            | DIE                                             # dieAction
            | MOVE direction (SPEED expr)?                    # moveAction
            | BECOME qualName                                 # becomeAction
            | SET qualName '=' expr                           # setAction
            ;
direction   : ALONG expr | TOWARD expr | AWAY FROM expr ;

embryoStmt  : ID '=' expr ';'                                 # shapeStmt
            | TISSUE qualName (WHERE expr)? ';'               # embryoTissueStmt
            | SET qualName '=' expr (WHERE expr)? ';'         # embryoSetStmt
            ;

// ANTLR gives earlier alternatives higher precedence. Highest first: ^ (right
// assoc.), unary -, * /, + -, comparisons and `in`, not, and, or.
expr        : postfix                                         # postfixExpr
            | <assoc=right> expr '^' expr                     # powExpr
            | '-' expr                                        # negExpr
            | expr op=('*' | '/') expr                        # mulExpr
            | expr op=('+' | '-') expr                        # addExpr
            | expr op=('<' | '<=' | '>' | '>=' | '==' | '!=') expr   # compareExpr
            | expr IN '[' expr ',' expr ']'                   # inExpr
            | NOT expr                                        # notExpr
            | expr AND expr                                   # andExpr
            | expr OR expr                                    # orExpr
            ;
// ^ binds tighter than unary minus: -x^2 is -(x^2); 2^-1 is allowed.
postfix     : primary ('.' ID)* ;
primary     : NUMBER                                          # numberLit
            | (TRUE | FALSE)                                  # boolLit
            | STRING                                          # stringLit
            | IS qualName                                     # isExpr
            | ID '(' (arg (',' arg)*)? ')'                    # callExpr
            | '(' expr (',' expr (',' expr)?)? ')'            # parenOrVec
            | ID                                              # nameExpr
            ;
qualName    : ID ('.' ID)* ;

IMPORT: 'import'; AS: 'as'; MODULE: 'module'; USE: 'use'; PARAM: 'param';
PROTEIN: 'protein'; TISSUE: 'tissue'; STATE: 'state'; FIELD: 'field'; GENE: 'gene';
WHEN: 'when'; ACTIVITY: 'activity'; PRODUCE: 'produce'; CONSUME: 'consume'; GROW: 'grow';
DIVIDE: 'divide'; DIE: 'die'; MOVE: 'move'; BECOME: 'become'; SET: 'set'; ALONG: 'along';
TOWARD: 'toward'; AWAY: 'away'; FROM: 'from'; SPEED: 'speed'; WORLD: 'world';
EMBRYO: 'embryo'; WHERE: 'where'; AND: 'and'; OR: 'or'; NOT: 'not'; IN: 'in'; IS: 'is';
TRUE: 'true'; FALSE: 'false';

NUMBER      : DIGITS ('.' DIGITS?)? EXPONENT? | '.' DIGITS EXPONENT? ;
fragment DIGITS   : [0-9]+ ;
fragment EXPONENT : [eE] [+-]? [0-9]+ ;
ID          : [A-Za-z_] [A-Za-z0-9_]* ;
STRING      : '"' (~["\\\r\n] | '\\' ~[\r\n])* '"' ;
LINE_COMMENT  : '//' ~[\r\n]* -> skip ;
BLOCK_COMMENT : '/*' .*? '*/' -> skip ;
WS          : [ \t\r\n\u000C]+ -> skip ;
// Anything else becomes one token so the parser, not the lexer, reports it once.
UNTERMINATED_STRING  : '"' (~["\\\r\n] | '\\' ~[\r\n])* ;
// A '/*' never closed: its body cannot contain '*/' (with `.*? EOF` this rule
// would out-match every closed comment followed by more text).
UNTERMINATED_COMMENT : '/*' (~'*' | '*'+ ~[*/])* '*'* EOF ;
BAD_CHAR    : . ;
