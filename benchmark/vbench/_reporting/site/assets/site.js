// Make every table marked "sortable" sort by a click on (or Enter in) its column header.
document.querySelectorAll("table.sortable").forEach(function (table) { new Tablesort(table); });
